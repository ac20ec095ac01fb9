// The simulated clock on one participant (dataplane/clock_topic.hpp), as ROS 2 has it.
#pragma once

#include <memory>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "comutar/result.hpp"
#include "dataplane/clock_topic.hpp"

namespace comutar::dds {

Result<std::unique_ptr<ClockTopic>> make_clock_topic(eprosima::fastdds::dds::DomainParticipant* participant,
                                                     eprosima::fastdds::dds::Publisher* publisher,
                                                     eprosima::fastdds::dds::Subscriber* subscriber);

}  // namespace comutar::dds
