// Device interfaces an action may use through its context. The simulator and real robot
// drivers implement them; a robot that lacks a device gives nullptr.
#pragma once

#include <optional>

#include "comutar/constraint.hpp"
#include "comutar/types.hpp"

namespace comutar {

class RangeSensor {
 public:
  virtual ~RangeSensor() = default;
  // The scan taken at or just before t; nullopt when the sensor produces nothing (failed, halted).
  virtual std::optional<RangeData> scan(Time t) = 0;
};

class OdometrySource {
 public:
  virtual ~OdometrySource() = default;
  // Dead-reckoned pose at t in the odometry frame; nullopt when unavailable.
  virtual std::optional<RobotPose> pose(Time t) = 0;
};

class VelocityActuator {
 public:
  virtual ~VelocityActuator() = default;
  virtual void command(double linear, double angular) = 0;  // m/s, rad/s
};

struct Devices {
  RangeSensor* range_sensor = nullptr;
  OdometrySource* odometry = nullptr;
  VelocityActuator* drive = nullptr;
};

}  // namespace comutar
