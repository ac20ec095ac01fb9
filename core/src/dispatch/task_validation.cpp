#include "dispatch/task_validation.hpp"

#include <algorithm>
#include <set>

#include "model/names.hpp"

namespace comutar {

namespace {

// The parameter's declarations by the actions that accomplish the kind, and what each says of
// `value`: ok from one of them is enough.
std::string check_value(const std::string& name, const ParamValue& value, const std::vector<const ParamSpec*>& specs) {
  std::string first;
  for (const ParamSpec* spec : specs) {
    Status s = spec->check(value);
    if (s.ok()) return {};
    if (first.empty()) first = s.message();
  }
  return first.empty() ? name + " is refused" : first;
}

}  // namespace

std::vector<std::string> check_task(const TaskEntry& task, const std::vector<RobotPresence>& robots) {
  std::vector<std::string> problems;
  if (robots.empty()) return problems;
  std::set<std::string> kinds;
  std::map<std::string, std::vector<const ParamSpec*>> declared;
  bool capable = false;
  for (const RobotPresence& r : robots) {
    for (const auto& a : r.actions) {
      kinds.insert(a.tasks.begin(), a.tasks.end());
      if (std::find(a.tasks.begin(), a.tasks.end(), task.kind) == a.tasks.end()) continue;
      capable = true;
      for (const ParamSpec& p : a.task_params) declared[p.name].push_back(&p);
    }
  }
  if (!capable) {
    std::string text = "/kind: no robot on the domain accomplishes '" + task.kind + "' (kinds: " + join_names(kinds);
    if (auto near = nearest_name(task.kind, std::vector<std::string>(kinds.begin(), kinds.end()))) {
      text += "; did you mean '" + *near + "'?";
    }
    problems.push_back(text + ")");
    return problems;
  }
  std::vector<std::string> names;
  for (const auto& [name, specs] : declared) names.push_back(name);
  for (const auto& [name, value] : task.params) {
    auto it = declared.find(name);
    if (it == declared.end()) {
      std::string text = "/params/" + name + ": no action that accomplishes '" + task.kind + "' declares it (declared: " +
                         join_names(names);
      if (auto near = nearest_name(name, names)) text += "; did you mean '" + *near + "'?";
      problems.push_back(text + ")");
      continue;
    }
    if (std::string why = check_value(name, value, it->second); !why.empty()) problems.push_back("/params/" + name + ": " + why);
  }
  return problems;
}

}  // namespace comutar
