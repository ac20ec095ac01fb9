// The roles of DDS Security (docs/security.md): what each participant may write. One list per
// role is both what the signed permissions document grants and what the data plane creates
// writers for, so the two cannot drift apart. Everyone may read every topic.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "comutar/result.hpp"

namespace comutar::security {

enum class Role {
  kDispatcher,  // announces rounds, awards them, withdraws (cancels) tasks, keeps the task table
  kRobot,       // presence, bids, start reports, coalition offers, progress, demands, its own data
  kMonitor,     // reads; may ask for data (a query) but writes nothing the framework acts on
  kOperator,    // submits and cancels tasks with a dispatcher (comutar task)
  kSimulator,   // comutar sim-server: the bodies' devices, the clock, and the dispatcher's part
};

const char* role_name(Role role);
// "robot" -> kRobot; an unknown name is an error that lists the roles.
Result<Role> parse_role(std::string_view name);
// The role names, for help texts: "dispatcher, robot, monitor, operator, simulator".
std::string role_names();

// The topic expressions (fnmatch patterns, as DDS Security's permissions take them) that a
// participant named `name` in `role` may write. A robot writes under its own name
// (`rt/<name>/*`) and, when its identity has one, under its body's ROS 2 namespace
// (`ros_namespace` "/warehouse/bot7": `rt/warehouse/bot7/*`, its cmd_vel there).
std::vector<std::string> publish_topics(Role role, const std::string& name, const std::string& ros_namespace = {});
// Whether `topic` matches one of them.
bool may_publish(Role role, const std::string& name, const std::string& topic, const std::string& ros_namespace = {});

}  // namespace comutar::security
