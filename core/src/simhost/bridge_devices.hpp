// The robot's end of the simulator on DDS: `comutar sim-server` publishes, per robot, its laser
// on rt/sim/<robot>/scan and its odometry on rt/sim/<robot>/odom, and takes velocity commands on
// rt/sim/<robot>/cmd_vel. A robot process (`comutar robot --sim-bridge`) uses BridgeDevices in
// place of an in-process body, and takes its clock from the simulator's odometry stamps (as ROS 2's
// use_sim_time does).
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "comutar/devices.hpp"
#include "dataplane/data_plane.hpp"

namespace comutar::simhost {

std::string sim_topic(const std::string& robot, const char* what);  // "rt/sim/<robot>/<what>"
// The QoS of the simulator's topics: sensors best effort, depth 1 (the newest sample matters, not
// every one); commands reliable, depth 1 (the last command always arrives).
ConnectionQos sim_sensor_qos();
ConnectionQos sim_command_qos();

class BridgeDevices {
 public:
  // `clock`, when given, is set to every newer odometry stamp: a clock that outlives the bridge,
  // safe to read from any thread.
  static Result<std::unique_ptr<BridgeDevices>> create(DataPlane& plane, const std::string& robot,
                                                       std::shared_ptr<std::atomic<double>> clock = nullptr);
  ~BridgeDevices();
  Devices devices();
  std::optional<double> clock() const;  // the newest odometry stamp: the simulator's time
  bool scanned() const;                  // a scan has come
  bool commands_matched() const;         // the simulator's command reader is matched here

 private:
  BridgeDevices() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
}  // namespace comutar::simhost
