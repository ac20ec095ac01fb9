// The task service's messages between their plain structs (dataplane/task_messages.hpp) and
// their generated DDS types (idl/comutar/msg/Dispatch.idl), both directions in one place.
#pragma once

#include <optional>

#include "comutar/msg/DispatchPubSubTypes.h"
#include "dataplane/task_messages.hpp"

namespace comutar {

msg::TaskRequest to_wire(const TaskRequestMessage& r);
// Empty for an op off the IDL's closed set (a newer or broken peer): the request is dropped.
std::optional<TaskRequestMessage> from_wire(const msg::TaskRequest& m);
msg::TaskReply to_wire(const TaskReplyMessage& r);
TaskReplyMessage from_wire(const msg::TaskReply& m);
// Empty for a state name that is not the service's.
std::optional<msg::TaskStatus> to_wire(const TaskStatusMessage& s);
std::optional<TaskStatusMessage> from_wire(const msg::TaskStatus& m);
msg::DispatcherBeat to_wire(const DispatcherBeatMessage& b);
DispatcherBeatMessage from_wire(const msg::DispatcherBeat& m);

}  // namespace comutar
