// The standard ROS 2 messages a robot's devices speak (docs/ros2.md), as plain C++: what the DDS
// bindings (dds/ros2_bindings.cpp) convert to and from the wire types of idl/ros2/. Only the
// planar part a ground robot uses is kept where ROS 2 carries 3-D (orientation is a yaw, z is 0).
// These are device topics, not information types: actions never see them; ros2/ turns them into
// the robot-pose, range-data and velocity commands of the SDK.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "comutar/information_type.hpp"

namespace comutar::ros2 {

// nav_msgs/Odometry: the base's pose in header.frame_id and its velocity in child_frame_id.
struct Odometry {
  double stamp = 0.0;  // header.stamp, ROS time in seconds
  std::string frame_id = "odom";
  std::string child_frame_id = "base_link";
  double x = 0.0, y = 0.0, yaw = 0.0;
  std::array<double, 36> pose_covariance{};  // row-major 6x6 of (x, y, z, roll, pitch, yaw)
  double linear = 0.0, angular = 0.0;        // twist.linear.x, twist.angular.z
  std::array<double, 36> twist_covariance{};
};

// sensor_msgs/LaserScan.
struct LaserScan {
  double stamp = 0.0;
  std::string frame_id = "laser";
  float angle_min = 0.0F, angle_max = 0.0F, angle_increment = 0.0F;
  float time_increment = 0.0F, scan_time = 0.0F;
  float range_min = 0.0F, range_max = 0.0F;
  std::vector<float> ranges;
  std::vector<float> intensities;
};

// geometry_msgs/Twist, planar: linear.x and angular.z (the other four are written 0).
struct Twist {
  double linear = 0.0;   // m/s
  double angular = 0.0;  // rad/s
};

// nav_msgs/OccupancyGrid with a planar origin.
struct OccupancyGrid {
  double stamp = 0.0;
  std::string frame_id = "map";
  float resolution = 0.05F;  // m per cell
  std::uint32_t width = 0, height = 0;
  double origin_x = 0.0, origin_y = 0.0, origin_yaw = 0.0;  // cell (0, 0)'s corner
  std::vector<std::int8_t> data;  // row-major; 0..100 occupied probability, -1 unknown
};

// The planar (x, y, yaw) block of ROS 2's row-major 6x6 covariance (x, y, z, roll, pitch, yaw):
// element (i, j) of the 3x3 is element planar_index(i, j) of the 6x6.
inline int planar_index(int i, int j) {
  constexpr int kPlanar[3] = {0, 1, 5};
  return 6 * kPlanar[i] + kPlanar[j];
}

// A quaternion's yaw and back (rotation about z only).
inline double yaw_of(double x, double y, double z, double w) {
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}
struct Quaternion {
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
};
inline Quaternion quaternion_of(double yaw) { return {0.0, 0.0, std::sin(yaw / 2.0), std::cos(yaw / 2.0)}; }

}  // namespace comutar::ros2

COMUTAR_INFORMATION_TYPE(comutar::ros2::Odometry, "ros2:nav_msgs/Odometry");
COMUTAR_INFORMATION_TYPE(comutar::ros2::LaserScan, "ros2:sensor_msgs/LaserScan");
COMUTAR_INFORMATION_TYPE(comutar::ros2::Twist, "ros2:geometry_msgs/Twist");
COMUTAR_INFORMATION_TYPE(comutar::ros2::OccupancyGrid, "ros2:nav_msgs/OccupancyGrid");
