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
#include <utility>
#include <vector>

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
  std::filesystem::path out;  // record the run and write its logs and figures here (empty: none)
  bool images = true;
  // One process per robot from this one command: a `comutar robot --sim-bridge` (this
  // executable) for each of the scenario's robots, started at its join time and stopped
  // (SIGTERM, a clean stop) at its leave time; their output goes to out/<robot>.log.
  bool spawn_robots = false;
  std::filesystem::path self;              // the comutar executable
  std::vector<std::string> plugin_paths;   // passed on to the robots
};

struct SimServerResult {
  int code = 0;           // the process exit code
  double duration = 0.0;  // simulated seconds run
  double wall_seconds = 0.0;
  // Under auction: the mean progress of all tasks over time (done 1, not yet inserted 0).
  std::vector<std::pair<double, double>> task_progress;
};
SimServerResult run_sim_server(int domain, double wait, const SimServerOptions& options);

}  // namespace comutar::cli
