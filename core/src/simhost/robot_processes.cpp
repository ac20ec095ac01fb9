#include "simhost/robot_processes.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <iomanip>
#include <iostream>

#include "model/format.hpp"
#include "simhost/spawn.hpp"

namespace comutar::simhost {

Status RobotProcesses::start(const RobotPlacement& place, double t) {
  const std::filesystem::path& dir = options_.scenario_dir;
  std::vector<std::string> args{options_.self.string()};
  for (const std::string& p : options_.plugin_paths) args.insert(args.end(), {"--plugin-path", p});
  if (options_.trust_plugin_paths) args.emplace_back("--trust-plugin-paths");
  args.insert(args.end(), {"--step-timeout", format_number(options_.step_timeout)});
  args.insert(args.end(), {"robot", (dir / place.manifest).string(), "--sim-bridge", "--world", options_.world.string(), "-d", std::to_string(options_.domain), "-w",
                           std::to_string(std::max(options_.wait, kSpawnedDiscoveryWait))});
  args.insert(args.end(), {"--transport", transport_name(options_.transport)});
  if (!options_.security.empty()) args.insert(args.end(), {"--security", (options_.security / place.robot.id).string()});
  if (!options_.scenario.empty()) args.insert(args.end(), {"--script", options_.scenario.string()});
  if (place.pose) {
    args.insert(args.end(), {"--pose", std::to_string(place.pose->x), std::to_string(place.pose->y),
                             std::to_string(place.pose->theta)});
  }
  const std::string log = options_.out.empty() ? "/dev/null" : (options_.out / (place.robot.id + ".log")).string();
  const bool again = started(place.robot.id);  // a restart goes on with the same log
  COMUTAR_ASSIGN_OR_RETURN(const pid_t pid, spawn(args, log, -1, "robot " + place.robot.id, again));
  std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] started robot " << place.robot.id
            << " (pid " << pid << ", log " << log << ")\n"
            << std::flush;
  pids_[place.robot.id] = {pid, false};
  return {};
}

bool RobotProcesses::running(const std::string& id) const {
  auto it = pids_.find(id);
  return it != pids_.end() && !it->second.stopped;
}

std::vector<std::pair<std::string, std::string>> RobotProcesses::exited() {
  std::vector<std::pair<std::string, std::string>> out;
  for (auto& [id, child] : pids_) {
    if (child.stopped || child.pid <= 0) continue;
    int status = 0;
    if (waitpid(child.pid, &status, WNOHANG) != child.pid) continue;
    child.pid = 0;
    child.stopped = true;
    out.emplace_back(id, how_it_ended(status));
  }
  return out;
}

void RobotProcesses::say_exited(const std::string& id, const std::string& how, double t) {
  std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] the process of robot " << id
            << " ended on its own (" << how << ")"
            << (options_.out.empty() ? "" : "; its log: " + (options_.out / (id + ".log")).string());
  if (options_.restart_after > 0.0) {
    restart_at_[id] = t + options_.restart_after;
    std::cout << "; it restarts at t=" << restart_at_[id];
  }
  std::cout << "\n" << std::flush;
}

Status RobotProcesses::restart_if_due(const RobotPlacement& place, double t) {
  auto due = restart_at_.find(place.robot.id);
  if (due == restart_at_.end() || due->second > t + 1e-9) return {};
  restart_at_.erase(due);
  if (place.leave_at && *place.leave_at <= t + 1e-9) return {};  // it has left the scenario meanwhile
  std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] robot " << place.robot.id << " restarts\n";
  return start(place, t);
}

void RobotProcesses::stop(const std::string& id) {
  auto it = pids_.find(id);
  if (it == pids_.end() || it->second.stopped) return;
  kill(it->second.pid, SIGTERM);
  it->second.stopped = true;
}

void RobotProcesses::stop_all() {
  for (auto& [id, child] : pids_) {
    if (!child.stopped) kill(child.pid, SIGTERM);
    child.stopped = true;
  }
  for (auto& [id, child] : pids_) {
    if (child.pid > 0) waitpid(child.pid, nullptr, 0);
    child.pid = 0;
  }
}

}  // namespace comutar::simhost
