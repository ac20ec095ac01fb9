// The in-process form of the built-in information types. Their DDS forms are in idl/; the
// layouts follow ROS 2 conventions (metres, radians, seconds).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "comutar/information_type.hpp"

namespace comutar {

struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

struct RobotPose {
  double stamp = 0.0;
  std::string frame_id = "map";
  std::string robot_id;
  Pose2D pose;
  std::array<double, 9> covariance{};  // row-major, (x, y, theta)
};

// Like Player's laser interface, a scan carries the sensor's pose when it was taken, in
// frame_id; ranges are measured from that origin, beam i at origin.theta + angle_min + i*angle_increment.
struct RangeData {
  double stamp = 0.0;
  std::string frame_id = "odom";
  Pose2D origin;
  float angle_min = 0.0F;
  float angle_increment = 0.0F;
  float range_min = 0.0F;
  float range_max = 0.0F;
  std::vector<float> ranges;  // a value outside [range_min, range_max] means no return
};

struct BoxPose {
  double stamp = 0.0;
  std::string frame_id;
  std::string box_id;
  Pose2D pose;
  double length = 0.0;
  double width = 0.0;
};

struct Circle {
  double x = 0.0;
  double y = 0.0;
  double radius = 0.0;
};

struct Obstacles {
  double stamp = 0.0;
  std::string frame_id;
  std::vector<Circle> obstacles;
};

// A drive command (m/s, rad/s), what a robot sends a simulator or a driver over the data plane.
struct VelocityCommand {
  double stamp = 0.0;
  std::string robot_id;
  double linear = 0.0;
  double angular = 0.0;
};

}  // namespace comutar

COMUTAR_INFORMATION_TYPE(comutar::RobotPose, "robot-pose");
COMUTAR_INFORMATION_TYPE(comutar::RangeData, "range-data");
COMUTAR_INFORMATION_TYPE(comutar::BoxPose, "box-pose");
COMUTAR_INFORMATION_TYPE(comutar::Obstacles, "obstacles");
COMUTAR_INFORMATION_TYPE(comutar::VelocityCommand, "velocity-command");
