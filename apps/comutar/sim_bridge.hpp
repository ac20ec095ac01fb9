// The simulator on DDS (the distributed mode's bridge): `comutar sim-server` runs a scenario's
// world and bodies in its own process and publishes, per robot, its laser on rt/sim/<robot>/scan
// and its odometry on rt/sim/<robot>/odom, and takes velocity commands on rt/sim/<robot>/cmd_vel.
// A robot process (`comutar robot --sim-bridge`) uses BridgeDevices in place of an in-process
// body, and takes its clock from the simulator's odometry stamps (as ROS 2's use_sim_time does).
#pragma once

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "comutar/devices.hpp"
#include "data_plane.hpp"

namespace comutar::cli {

std::string sim_topic(const std::string& robot, const char* what);  // "rt/sim/<robot>/<what>"

class BridgeDevices {
 public:
  static Result<std::unique_ptr<BridgeDevices>> create(DataPlane& plane, const std::string& robot);
  ~BridgeDevices();
  Devices devices();
  std::optional<double> clock() const;  // the newest odometry stamp: the simulator's time

 private:
  BridgeDevices() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SimServerOptions {
  std::filesystem::path scenario;
  double speed = 1.0;     // simulated seconds per wall-clock second
  double duration = 0.0;  // s of simulated time; 0: the scenario's
  unsigned seed = 1;
};

}  // namespace comutar::cli
