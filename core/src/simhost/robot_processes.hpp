// The robot processes a one-command distributed run starts: `comutar robot --sim-bridge`, one per
// scenario robot, its output in out/<robot>.log (or discarded), stopped with SIGTERM (a clean
// stop); or, robots_per_process > 1, `comutar fleet --sim-bridge` for groups of robots, each
// group's output in out/fleet_<k>.log.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "comutar/result.hpp"
#include "dataplane/data_plane.hpp"
#include "manifest/manifest.hpp"

namespace comutar::simhost {

// The least discovery wait of the processes started here (robots, the dispatcher) and of this
// process for them: under 30 % packet loss a robot has taken more than 10 s to discover the
// simulator's topics. A process that dies is noticed at once, whatever the wait.
inline constexpr double kSpawnedDiscoveryWait = 20.0;

struct RobotProcessOptions {
  std::filesystem::path self;             // the comutar executable
  std::vector<std::string> plugin_paths;  // passed on to the robots
  std::filesystem::path scenario;         // its script's steps run in the robots' processes
  std::filesystem::path scenario_dir;     // robot manifests are relative to it
  std::filesystem::path world;
  std::filesystem::path out;              // logs go to out/<robot>.log (empty: discarded)
  int domain = 0;
  double wait = 2.0;
  bool spawn = false;                     // false: the robots are someone else's processes
  DataPlaneOptions::Transport transport = DataPlaneOptions::Transport::kDefault;  // passed on
  // A robot whose process ended on its own (a crash, a kill) is started again this many
  // simulated seconds later, as a service manager's Restart=on-failure would; 0: never.
  double restart_after = 0.0;
  // DDS Security: the folder of the robots' identities, each robot's in <it>/<robot id>; empty: off.
  std::filesystem::path security;
  bool trust_plugin_paths = false;  // --trust-plugin-paths for each
  double step_timeout = 10.0;       // --step-timeout for each (PluginWatch::watchdog)
  // Robots hosted by one process (`comutar fleet`, one DDS participant); 1: a process each.
  std::size_t robots_per_process = 1;
};

// The groups of robots that start together at t = 0, one process each: the robots that stay
// from start to end, in the scenario's order, `per_process` at a time; a robot that leaves
// before the end has a process of its own (it stops alone). Robots that join later are not in
// any: each starts alone at its time.
std::vector<std::vector<RobotPlacement>> initial_groups(const std::vector<RobotPlacement>& robots, std::size_t per_process);

class RobotProcesses {
 public:
  explicit RobotProcesses(RobotProcessOptions options) : options_(std::move(options)) {}
  ~RobotProcesses() { stop_all(); }
  RobotProcesses(const RobotProcesses&) = delete;
  RobotProcesses& operator=(const RobotProcesses&) = delete;

  // Starts one process for the robots of `group` (and says so on stdout, with its log); `t` is
  // the simulated time.
  Status start(const std::vector<RobotPlacement>& group, double t);
  Status start(const RobotPlacement& place, double t) { return start(std::vector<RobotPlacement>{place}, t); }
  bool started(const std::string& id) const { return of_.count(id) != 0; }
  bool running(const std::string& id) const;
  // Robots this process did not start are someone else's: what they report counts.
  bool running_or_unspawned(const std::string& id) const { return !options_.spawn || running(id); }
  // Robots whose process ended without being told to, and how ("exit status 1"), each once
  // (every robot of a process that hosted several).
  std::vector<std::pair<std::string, std::string>> exited();
  // Says so, and schedules its process's restart when restart_after is set.
  void say_exited(const std::string& id, const std::string& how, double t);
  // Starts again every process whose restart is due at `t` (its log appended to), without the
  // robots that have left the scenario meanwhile.
  Status restart_if_due(double t);
  // A clean stop: the robot releases what it holds and leaves the domain (reaped at the end);
  // so do the robots that share its process.
  void stop(const std::string& id);
  void stop_all();

 private:
  struct Child {
    std::vector<RobotPlacement> robots;
    std::filesystem::path log;
    pid_t pid = 0;  // 0 once reaped
    bool stopped = false;
    double restart_at = -1.0;  // simulated time; < 0: none due
  };
  std::vector<std::string> arguments(const std::vector<RobotPlacement>& group) const;
  Child* child_of(const std::string& id);
  const Child* child_of(const std::string& id) const;

  RobotProcessOptions options_;
  std::vector<Child> children_;           // one per process started (a restart reuses its own)
  std::map<std::string, std::size_t> of_;  // robot id: its process in children_
};

}  // namespace comutar::simhost
