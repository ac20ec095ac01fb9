// The robot processes a one-command distributed run starts: `comutar robot --sim-bridge`, one per
// scenario robot, its output in out/<robot>.log (or discarded), stopped with SIGTERM (a clean stop).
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
};

class RobotProcesses {
 public:
  explicit RobotProcesses(RobotProcessOptions options) : options_(std::move(options)) {}
  ~RobotProcesses() { stop_all(); }
  RobotProcesses(const RobotProcesses&) = delete;
  RobotProcesses& operator=(const RobotProcesses&) = delete;

  // Starts the robot's process (and says so on stdout, with its log); `t` is the simulated time.
  Status start(const RobotPlacement& place, double t);
  bool started(const std::string& id) const { return pids_.count(id) != 0; }
  bool running(const std::string& id) const;
  // Robots this process did not start are someone else's: what they report counts.
  bool running_or_unspawned(const std::string& id) const { return !options_.spawn || running(id); }
  // Robots whose process ended without being told to, and how ("exit status 1"), each once.
  std::vector<std::pair<std::string, std::string>> exited();
  // Says so, and schedules its restart when restart_after is set.
  void say_exited(const std::string& id, const std::string& how, double t);
  // Starts the robot's process again when its restart is due at `t` (its log appended to).
  Status restart_if_due(const RobotPlacement& place, double t);
  // A clean stop: the robot releases what it holds and leaves the domain (reaped at the end).
  void stop(const std::string& id);
  void stop_all();

 private:
  struct Child {
    pid_t pid = 0;  // 0 once reaped
    bool stopped = false;
  };
  RobotProcessOptions options_;
  std::map<std::string, Child> pids_;
  std::map<std::string, double> restart_at_;  // simulated time
};

}  // namespace comutar::simhost
