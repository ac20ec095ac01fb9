#include "ros2/ros2_topics.hpp"

#include "model/names.hpp"

namespace comutar::ros2 {

std::string normalized_namespace(std::string_view ns) { return normalized_ros2_namespace(ns); }

std::string topic(std::string_view ns, std::string_view name) {
  const std::string n = normalized_namespace(ns);
  return "rt/" + (n.empty() ? std::string() : n + "/") + std::string(name);
}

Status check_namespace(std::string_view ns) { return check_ros2_namespace(ns); }

namespace {

ConnectionQos ros2_qos(Reliability reliability, Durability durability, std::size_t depth) {
  ConnectionQos q;
  q.reliability = reliability;
  q.durability = durability;
  q.history_depth = depth;
  q.ros2_liveliness = true;
  return q;
}

}  // namespace

ConnectionQos sensor_qos() { return ros2_qos(Reliability::kBestEffort, Durability::kVolatile, 5); }
ConnectionQos command_qos() { return ros2_qos(Reliability::kReliable, Durability::kVolatile, 10); }
ConnectionQos map_qos() { return ros2_qos(Reliability::kReliable, Durability::kTransientLocal, 1); }

}  // namespace comutar::ros2
