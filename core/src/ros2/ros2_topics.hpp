// A robot's devices as ROS 2 names them (docs/ros2.md): topics under the robot's namespace, and
// the QoS rclcpp gives each by default, so that a ROS 2 base driver and comutar match with no
// configuration on either side.
#pragma once

#include <string>
#include <string_view>

#include "comutar/result.hpp"
#include "dataplane/connection_qos.hpp"

namespace comutar::ros2 {

// "rt/<ns>/<name>" (ROS 2's topic prefix on DDS); an empty namespace gives "rt/<name>".
std::string topic(std::string_view ns, std::string_view name);

// A namespace is one or more ROS 2 name tokens separated by '/', with an optional leading '/'
// ("r1", "/fleet/r1"). The error says which token breaks which rule.
Status check_namespace(std::string_view ns);
// The namespace without its leading '/'.
std::string normalized_namespace(std::string_view ns);

// rclcpp::SensorDataQoS: best effort, volatile, keep last 5 (odom, scan).
ConnectionQos sensor_qos();
// rclcpp's default QoS: reliable, volatile, keep last 10 (cmd_vel).
ConnectionQos command_qos();
// nav2's map server: reliable, transient local, keep last 1 (map), so a late joiner gets it.
ConnectionQos map_qos();

}  // namespace comutar::ros2
