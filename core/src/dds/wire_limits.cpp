#include "dds/wire_limits.hpp"

#include <array>
#include <utility>

namespace comutar::dds {
namespace {

constexpr std::uint32_t KiB = 1024;

// Sized for the largest legitimate sample with room to spare: a joint round of a few hundred
// tasks, a robot with a hundred actions, a laser of 8192 beams, a map of 2000 × 2000 cells. A
// high-rate or many-per-robot topic gets less: a history pays its limit for each sample it holds.
constexpr std::array<std::pair<std::string_view, std::uint32_t>, 27> kLimits{{
    {"comutar::msg::dds_::Announcement_", 256 * KiB},
    {"comutar::msg::dds_::BidReply_", 128 * KiB},
    {"comutar::msg::dds_::Award_", 256 * KiB},
    {"comutar::msg::dds_::StartReport_", 16 * KiB},
    {"comutar::msg::dds_::Withdrawal_", 1 * KiB},
    {"comutar::msg::dds_::ProducerRequest_", 4 * KiB},
    {"comutar::msg::dds_::OfferReply_", 16 * KiB},
    {"comutar::msg::dds_::OfferRelease_", 1 * KiB},
    {"comutar::msg::dds_::ProgressReport_", 16 * KiB},
    {"comutar::msg::dds_::ProgressAck_", 1 * KiB},
    {"comutar::msg::dds_::RobotAnnouncement_", 64 * KiB},
    {"comutar::msg::dds_::QueryRequest_", 4 * KiB},
    {"comutar::msg::dds_::QueryAnswer_", 4 * KiB},
    {"comutar::msg::dds_::DemandMessage_", 64 * KiB},
    {"comutar::msg::dds_::TaskRequest_", 8 * KiB},
    {"comutar::msg::dds_::TaskReply_", 8 * KiB},
    {"comutar::msg::dds_::TaskStatus_", 16 * KiB},
    {"comutar::msg::dds_::DispatcherBeat_", 1 * KiB},
    {"comutar::msg::dds_::RobotPose_", 1 * KiB},
    {"comutar::msg::dds_::BoxPose_", 1 * KiB},
    {"comutar::msg::dds_::VelocityCommand_", 1 * KiB},
    {"comutar::msg::dds_::RangeData_", 128 * KiB},
    {"nav_msgs::msg::dds_::Odometry_", 4 * KiB},
    {"sensor_msgs::msg::dds_::LaserScan_", 128 * KiB},
    {"geometry_msgs::msg::dds_::Twist_", 1 * KiB},
    {"nav_msgs::msg::dds_::OccupancyGrid_", 4 * 1024 * KiB},
    {"rosgraph_msgs::msg::dds_::Clock_", 1 * KiB},
}};

}  // namespace

std::uint32_t wire_limit(std::string_view type_name) {
  for (const auto& [name, bytes] : kLimits) {
    if (name == type_name) return bytes;
  }
  return kDefaultWireLimit;
}

eprosima::fastdds::dds::TopicDataType* bounded(eprosima::fastdds::dds::TopicDataType* t) {
  t->m_typeSize = wire_limit(t->getName()) + 4;  // and the encapsulation header
  t->auto_fill_type_information(false);
  t->auto_fill_type_object(false);
  return t;
}

std::string past_wire_limit(const std::string& topic, std::string_view type_name, std::size_t bytes) {
  const std::uint32_t limit = wire_limit(type_name);
  if (bytes <= limit) return {};
  return "a " + std::to_string(bytes) + "-byte sample cannot go on " + topic + ": " + std::string(type_name) +
         " samples are at most " + std::to_string(limit) + " bytes (dds/wire_limits.cpp)";
}

}  // namespace comutar::dds
