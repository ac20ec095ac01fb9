// ROS 2's graph on one participant (docs/ros2.md): rmw_dds_common/msg/ParticipantEntitiesInfo on
// ros_discovery_info, as every ROS 2 participant publishes it, so that `ros2 node list` shows a
// comutar process as a node and `ros2 node info` its topics. The GUIDs are 16 bytes from Iron on
// and 24 in Humble and before: the layout follows $ROS_DISTRO (humble, galactic, foxy: 24).
#pragma once

#include <map>
#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "comutar/result.hpp"

namespace comutar::dds {

inline constexpr const char* kRosDiscoveryTopic = "ros_discovery_info";

// The nodes a participant holds beside its own: one per robot it hosts (DataPlane::host), keyed
// by robot id, and which robot each of its readers and writers belongs to (an entity no robot
// claims is the participant's own node's).
struct HostedRosNodes {
  struct Name {
    std::string name, ns;
  };
  std::map<std::string, Name> nodes;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::string> owner;
};

class RosDiscovery {
 public:
  virtual ~RosDiscovery() = default;
  // Publishes the participant's nodes again with every reader and writer it has now, each in its
  // owner's node.
  virtual Status refresh(const HostedRosNodes& hosted) = 0;
};

// The node `name` in `ns` ("/" or "/fleet") for `participant`, whose readers and writers are those
// of `subscriber` and `publisher`, and the nodes of `hosted`; published once now.
Result<std::unique_ptr<RosDiscovery>> make_ros_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                                         eprosima::fastdds::dds::Publisher* publisher,
                                                         eprosima::fastdds::dds::Subscriber* subscriber,
                                                         const std::string& name, const std::string& ns,
                                                         const HostedRosNodes& hosted);

// Whether $ROS_DISTRO names a distribution whose GUIDs are 24 bytes.
bool ros_distro_has_long_gids();

}  // namespace comutar::dds
