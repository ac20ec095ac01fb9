// The task service's three topics on one participant (dataplane/task_messages.hpp).
#pragma once

#include <memory>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "comutar/result.hpp"
#include "dataplane/task_messages.hpp"
#include "dds/channel.hpp"

namespace comutar::dds {

Result<std::unique_ptr<TaskTopics>> make_task_topics(eprosima::fastdds::dds::DomainParticipant* participant,
                                                     eprosima::fastdds::dds::Publisher* publisher,
                                                     eprosima::fastdds::dds::Subscriber* subscriber,
                                                     const WriteAccess& access = {});

}  // namespace comutar::dds
