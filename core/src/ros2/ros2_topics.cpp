#include "ros2/ros2_topics.hpp"

#include "model/names.hpp"

namespace comutar::ros2 {

std::string normalized_namespace(std::string_view ns) {
  while (!ns.empty() && ns.front() == '/') ns.remove_prefix(1);
  return std::string(ns);
}

std::string topic(std::string_view ns, std::string_view name) {
  const std::string n = normalized_namespace(ns);
  return "rt/" + (n.empty() ? std::string() : n + "/") + std::string(name);
}

Status check_namespace(std::string_view ns) {
  const std::string n = normalized_namespace(ns);
  if (n.empty()) return Error(ErrorCode::kInvalidArgument, "namespace '" + std::string(ns) + "' is empty");
  std::size_t start = 0;
  while (start <= n.size()) {
    const std::size_t end = n.find('/', start);
    const std::string token = n.substr(start, end == std::string::npos ? std::string::npos : end - start);
    COMUTAR_RETURN_IF_ERROR(check_ros2_token("namespace '" + std::string(ns) + "': token", token));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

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
