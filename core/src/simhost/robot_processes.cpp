#include "simhost/robot_processes.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <iomanip>
#include <iostream>

#include "model/format.hpp"
#include "simhost/spawn.hpp"

namespace comutar::simhost {

std::vector<std::vector<RobotPlacement>> initial_groups(const std::vector<RobotPlacement>& robots, std::size_t per_process) {
  std::vector<std::vector<RobotPlacement>> groups;
  std::vector<RobotPlacement> staying;
  for (const RobotPlacement& place : robots) {
    if (place.join_at > 0) continue;
    if (place.leave_at || per_process <= 1) {
      groups.push_back({place});
    } else {
      staying.push_back(place);
    }
  }
  for (std::size_t i = 0; i < staying.size(); i += per_process) {
    const auto end = staying.begin() + static_cast<std::ptrdiff_t>(std::min(staying.size(), i + per_process));
    groups.emplace_back(staying.begin() + static_cast<std::ptrdiff_t>(i), end);
  }
  return groups;
}

// `comutar robot --sim-bridge` for one robot; `comutar fleet --sim-bridge` for several (their
// poses are the simulator's bodies').
std::vector<std::string> RobotProcesses::arguments(const std::vector<RobotPlacement>& group) const {
  const std::filesystem::path& dir = options_.scenario_dir;
  std::vector<std::string> args{options_.self.string()};
  for (const std::string& p : options_.plugin_paths) args.insert(args.end(), {"--plugin-path", p});
  if (options_.trust_plugin_paths) args.emplace_back("--trust-plugin-paths");
  args.insert(args.end(), {"--step-timeout", format_number(options_.step_timeout)});
  args.emplace_back(group.size() == 1 ? "robot" : "fleet");
  for (const RobotPlacement& place : group) args.push_back((dir / place.manifest).string());
  args.insert(args.end(), {"--sim-bridge", "--world", options_.world.string(), "-d", std::to_string(options_.domain), "-w",
                           std::to_string(std::max(options_.wait, kSpawnedDiscoveryWait))});
  args.insert(args.end(), {"--transport", transport_name(options_.transport)});
  if (!options_.security.empty()) {  // a robot's identity; a fleet's, the folder of its robots' identities
    args.insert(args.end(), {"--security", (group.size() == 1 ? options_.security / group.front().robot.id : options_.security).string()});
  }
  if (!options_.scenario.empty()) args.insert(args.end(), {"--script", options_.scenario.string()});
  const RobotPlacement& place = group.front();
  if (group.size() == 1 && place.pose) {
    args.insert(args.end(), {"--pose", std::to_string(place.pose->x), std::to_string(place.pose->y),
                             std::to_string(place.pose->theta)});
  }
  return args;
}

Status RobotProcesses::start(const std::vector<RobotPlacement>& group, double t) {
  if (group.empty()) return {};
  Child* child = child_of(group.front().robot.id);
  const bool again = child != nullptr;  // a restart goes on with the same log
  if (!again) {
    Child fresh;
    fresh.robots = group;
    const std::string name = group.size() == 1 ? group.front().robot.id : "fleet_" + std::to_string(children_.size() + 1);
    fresh.log = options_.out.empty() ? std::filesystem::path("/dev/null") : options_.out / (name + ".log");
    for (const RobotPlacement& place : group) of_[place.robot.id] = children_.size();
    children_.push_back(std::move(fresh));
    child = &children_.back();
  }
  std::string ids;
  for (const RobotPlacement& place : child->robots) ids += (ids.empty() ? "" : " ") + place.robot.id;
  const std::string who = (child->robots.size() == 1 ? "robot " : "robots ") + ids;
  COMUTAR_ASSIGN_OR_RETURN(const pid_t pid, spawn(arguments(child->robots), child->log.string(), -1, who, again));
  std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] started " << who
            << (child->robots.size() == 1 ? "" : " in one process") << " (pid " << pid << ", log " << child->log.string() << ")\n"
            << std::flush;
  child->pid = pid;
  child->stopped = false;
  child->restart_at = -1.0;
  return {};
}

RobotProcesses::Child* RobotProcesses::child_of(const std::string& id) {
  auto it = of_.find(id);
  return it == of_.end() ? nullptr : &children_[it->second];
}

const RobotProcesses::Child* RobotProcesses::child_of(const std::string& id) const {
  auto it = of_.find(id);
  return it == of_.end() ? nullptr : &children_[it->second];
}

bool RobotProcesses::running(const std::string& id) const {
  const Child* child = child_of(id);
  return child != nullptr && !child->stopped;
}

std::vector<std::pair<std::string, std::string>> RobotProcesses::exited() {
  std::vector<std::pair<std::string, std::string>> out;
  for (Child& child : children_) {
    if (child.stopped || child.pid <= 0) continue;
    int status = 0;
    if (waitpid(child.pid, &status, WNOHANG) != child.pid) continue;
    child.pid = 0;
    child.stopped = true;
    for (const RobotPlacement& place : child.robots) out.emplace_back(place.robot.id, how_it_ended(status));
  }
  return out;
}

void RobotProcesses::say_exited(const std::string& id, const std::string& how, double t) {
  Child* child = child_of(id);
  if (child == nullptr) return;
  std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] the process of robot " << id
            << " ended on its own (" << how << ")" << (options_.out.empty() ? "" : "; its log: " + child->log.string());
  if (options_.restart_after > 0.0) {
    if (child->restart_at < 0) child->restart_at = t + options_.restart_after;
    std::cout << "; it restarts at t=" << child->restart_at;
  }
  std::cout << "\n" << std::flush;
}

Status RobotProcesses::restart_if_due(double t) {
  for (Child& child : children_) {
    if (child.restart_at < 0 || child.restart_at > t + 1e-9) continue;
    child.restart_at = -1.0;
    std::erase_if(child.robots, [t](const RobotPlacement& p) { return p.leave_at && *p.leave_at <= t + 1e-9; });
    if (child.robots.empty()) continue;  // it has left the scenario meanwhile
    for (const RobotPlacement& place : child.robots) {
      std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] robot " << place.robot.id << " restarts\n";
    }
    COMUTAR_RETURN_IF_ERROR(start(child.robots, t));
  }
  return {};
}

void RobotProcesses::stop(const std::string& id) {
  Child* child = child_of(id);
  if (child == nullptr || child->stopped) return;
  kill(child->pid, SIGTERM);
  child->stopped = true;
}

void RobotProcesses::stop_all() {
  for (Child& child : children_) {
    if (!child.stopped && child.pid > 0) kill(child.pid, SIGTERM);
    child.stopped = true;
  }
  for (Child& child : children_) {
    if (child.pid > 0) waitpid(child.pid, nullptr, 0);
    child.pid = 0;
  }
}

}  // namespace comutar::simhost
