// The framework's messages between their plain structs (dataplane/data_plane.hpp) and their
// generated DDS types (idl/comutar/msg/Framework.idl): one place for every field of the query and demand
// topics, in both directions. The auction's are in auction_codec.hpp.
#pragma once

#include <optional>

#include "comutar/msg/FrameworkPubSubTypes.h"
#include "comutar/result.hpp"
#include "dataplane/data_plane.hpp"
#include "dataplane/robot_state.hpp"

namespace comutar {

msg::QueryRequest to_wire(const QueryRequestMessage& r);
QueryRequestMessage from_wire(const msg::QueryRequest& m);
msg::QueryAnswer to_wire(const QueryAnswerMessage& a);
QueryAnswerMessage from_wire(const msg::QueryAnswer& m);
// A plugin-defined value cannot travel: an error names the demand.
// One demand's value; nullopt for a plugin-defined value (it has no wire form).
std::optional<msg::DemandValue> value_to_wire(const DemandMessage::Value& v);
DemandMessage::Value value_from_wire(const msg::DemandValue& w);
Result<msg::DemandMessage> to_wire(const DemandMessage& d);
// Empty for a kind off the IDL's closed set (a newer or broken peer): the message is dropped.
std::optional<DemandMessage> from_wire(const msg::DemandMessage& m);
// A task parameter's declaration (name, type, range; not its default); empty for an unknown type.
// A robot's presence on rt/comutar/robots.
msg::RobotAnnouncement to_wire(const RobotPresence& robot);
RobotPresence from_wire(const msg::RobotAnnouncement& a);

msg::ParamInfo param_to_wire(const ParamSpec& p);
std::optional<ParamSpec> param_from_wire(const msg::ParamInfo& m);

msg::RobotState to_wire(const RobotStateMessage& s);
RobotStateMessage from_wire(const msg::RobotState& m);

}  // namespace comutar
