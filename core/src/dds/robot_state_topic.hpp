// Robots' states on one participant (dataplane/robot_state.hpp): a keyed table, the newest state
// per robot, RELIABLE and TRANSIENT_LOCAL, so a dashboard started late sees every robot at once.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "comutar/msg/FrameworkPubSubTypes.h"
#include "comutar/result.hpp"
#include "dataplane/robot_state.hpp"
#include "dds/channel.hpp"

namespace comutar::dds {

// `speaks_for(robot, participant)`: whether that participant's presence holds the robot's id.
using SpeaksFor = std::function<bool(const std::string& robot, const ParticipantKey& participant)>;
Result<std::unique_ptr<RobotStateTopic>> make_robot_state_topic(eprosima::fastdds::dds::DomainParticipant* participant,
                                                                eprosima::fastdds::dds::Publisher* publisher,
                                                                eprosima::fastdds::dds::Subscriber* subscriber,
                                                                SpeaksFor speaks_for);

}  // namespace comutar::dds
