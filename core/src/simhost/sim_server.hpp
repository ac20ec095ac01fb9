// The simulator as its own DDS process (`comutar sim-server`, and `comutar sim --processes`): a
// scenario's world and bodies as ROS 2 bases (rt/<robot>/odom, scan, cmd_vel; rt/clock; rt/map:
// docs/ros2.md), the task supervisor when the scenario is auctioned, and the run's records and
// figures.
#pragma once

#include <atomic>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "comutar/result.hpp"
#include "dataplane/data_plane.hpp"

namespace comutar::simhost {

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
  bool trust_plugin_paths = false;         // likewise (--trust-plugin-paths)
  double step_timeout = 10.0;              // likewise (--step-timeout)
  // With spawn_robots: robots hosted by one process (`comutar fleet --sim-bridge`, one DDS
  // participant; under DDS Security, one each), the robots that stay from start to end grouped
  // in the scenario's order (simhost::initial_groups); 1: a process per robot.
  std::size_t robots_per_process = 1;
  // Set to a signal's number (SIGTERM, SIGINT) to end the run early as it ends at its end: the
  // summary, the dispatcher and robots stopped, the records written; the run is then an error.
  const std::atomic<int>* stop_signal = nullptr;
  // This process's participant and every process it starts use it.
  DataPlaneOptions::Transport transport = DataPlaneOptions::Transport::kDefault;
  // DDS Security: this process's identity folder (DIR/NAME, role simulator); the processes it
  // starts use their siblings, DIR/dispatcher and DIR/<robot id>. Empty: off.
  std::string security;
  // With spawn_robots: a robot process that ends on its own (crash, kill) is started again this
  // many simulated seconds later (simhost::RobotProcessOptions::restart_after); 0: never.
  double restart_after = 0.0;
  double holder_lease = kDefaultHolderLease;  // the dispatcher's --holder-lease (fencing); 0: none
  int http_port = -1;  // the dispatcher's --http (with spawn_robots): its API and dashboard; -1: none
  std::string http_host = "127.0.0.1", http_token;
};

struct SimServerSummary {
  double duration = 0.0;  // simulated seconds run
  double wall_seconds = 0.0;
  // Under auction: the mean progress of all tasks over time (done 1, not yet inserted 0).
  std::vector<std::pair<double, double>> task_progress;
  bool all_tasks_completed = true;  // false when a scenario's auctioned task did not complete
};
// Runs the scenario's world on domain `domain` until its duration (or every task is done); `wait`
// is the robots' discovery wait, passed on to the processes it starts. Prints what happens as it
// goes; an error when the run could not start or its records could not be written.
Result<SimServerSummary> run_sim_server(int domain, double wait, const SimServerOptions& options);

}  // namespace comutar::simhost
