#include "security/roles.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <array>

#include "model/names.hpp"

namespace comutar::security {
namespace {

struct RoleName {
  Role role;
  const char* name;
};
constexpr std::array<RoleName, 5> kRoles{{{Role::kDispatcher, "dispatcher"},
                                          {Role::kRobot, "robot"},
                                          {Role::kMonitor, "monitor"},
                                          {Role::kOperator, "operator"},
                                          {Role::kSimulator, "simulator"}}};

// ROS 2's graph (`ros2 node list`) and the query protocol's request: every participant says
// which node it is, and whoever reads data asks for it.
const std::vector<std::string> kEveryone = {"ros_discovery_info", "rt/comutar/queries"};

const std::vector<std::string> kDispatcherTopics = {
    "rt/comutar/auction/announce", "rt/comutar/auction/award", "rt/comutar/auction/withdraw",
    "rt/comutar/progress/ack",     "rt/comutar/tasks",         "rt/comutar/tasks/reply",
    "rt/comutar/dispatchers"};

std::vector<std::string> robot_topics(const std::string& name, const std::string& ros_namespace) {
  std::vector<std::string> topics = {"rt/comutar/robots",
          "rt/comutar/auction/bids",
          "rt/comutar/auction/started",
          "rt/comutar/coalition/request",
          "rt/comutar/coalition/offer",
          "rt/comutar/coalition/release",
          "rt/comutar/progress",
          "rt/comutar/demands",
          "rt/comutar/query_answers",
          "rt/comutar/robot_states",
          "rt/" + name + "/*"};  // its sensor databases and its body's commands, under its own name
  const std::string ns = normalized_ros2_namespace(ros_namespace);
  if (!ns.empty() && ns != name) topics.push_back("rt/" + ns + "/*");  // its body's, in another namespace
  return topics;
}

}  // namespace

const char* role_name(Role role) {
  for (const auto& r : kRoles) {
    if (r.role == role) return r.name;
  }
  return "?";
}

std::string role_names() {
  std::string out;
  for (const auto& r : kRoles) out += (out.empty() ? "" : ", ") + std::string(r.name);
  return out;
}

Result<Role> parse_role(std::string_view name) {
  for (const auto& r : kRoles) {
    if (name == r.name) return r.role;
  }
  return Error(ErrorCode::kInvalidArgument, "unknown role '" + std::string(name) + "' (roles: " + role_names() + ")");
}

std::vector<std::string> publish_topics(Role role, const std::string& name, const std::string& ros_namespace) {
  std::vector<std::string> topics = kEveryone;
  const auto add = [&](const std::vector<std::string>& more) { topics.insert(topics.end(), more.begin(), more.end()); };
  switch (role) {
    case Role::kDispatcher:
      add(kDispatcherTopics);
      break;
    case Role::kRobot:
      add(robot_topics(name, ros_namespace));
      break;
    case Role::kMonitor:
      break;
    case Role::kOperator:
      add({"rt/comutar/tasks/request"});
      break;
    case Role::kSimulator:
      add(kDispatcherTopics);
      add({"rt/clock", "rt/map", "rt/*/odom", "rt/*/scan", "rt/comutar/tasks/request"});  // it submits the scenario's tasks
      break;
  }
  return topics;
}

bool may_publish(Role role, const std::string& name, const std::string& topic, const std::string& ros_namespace) {
  const auto topics = publish_topics(role, name, ros_namespace);
  return std::any_of(topics.begin(), topics.end(),
                     [&](const std::string& p) { return ::fnmatch(p.c_str(), topic.c_str(), 0) == 0; });
}

}  // namespace comutar::security
