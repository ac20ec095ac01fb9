#include "allocation/task_check.hpp"

#include <algorithm>
#include <set>

#include "model/names.hpp"

namespace comutar {
namespace {

struct Capable {
  Robot* robot;
  std::string instance;
  const ActionManifest* manifest;
};

std::string suggestion(const std::string& word, const std::set<std::string>& names) {
  auto near = nearest_name(word, std::vector<std::string>(names.begin(), names.end()));
  return near ? "; did you mean '" + *near + "'?" : "";
}

// Some instance that accomplishes the kind accepts the task's parameters; else the first's reason.
std::optional<std::string> refused_by_all(const TaskEntry& task, const std::vector<Capable>& capable) {
  std::optional<std::string> first;
  const TaskSpec spec{task.id, task.kind, Parameters(task.params)};
  for (const Capable& c : capable) {
    Status s = c.robot->configure_for_task(c.instance, spec);
    if (s.ok()) {
      (void)c.robot->configure_for_task(c.instance, TaskSpec{});  // back to the manifest's parameters
      return std::nullopt;
    }
    if (!first) first = c.robot->id() + "/" + c.instance + ": " + s.message();
  }
  return first;
}

}  // namespace

std::vector<std::string> check_tasks(const std::vector<TaskEntry>& tasks, const std::vector<Robot*>& robots) {
  std::vector<std::string> problems;
  std::set<std::string> kinds;
  for (Robot* r : robots) {
    for (const std::string& inst : r->instances()) {
      for (const std::string& k : r->manifest_of(inst)->tasks) kinds.insert(k);
    }
  }
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const TaskEntry& task = tasks[i];
    const std::string at = "/tasks/" + std::to_string(i);
    std::vector<Capable> capable;
    std::set<std::string> declared;
    for (Robot* r : robots) {
      for (const std::string& inst : r->instances()) {
        const ActionManifest* m = r->manifest_of(inst);
        if (std::find(m->tasks.begin(), m->tasks.end(), task.kind) == m->tasks.end()) continue;
        if (*r->state(inst) != ActionState::kIdle) continue;
        capable.push_back({r, inst, m});
        for (const ParamSpec& p : m->params) declared.insert(p.name);
      }
    }
    if (capable.empty()) {
      problems.push_back(at + "/kind: no robot has an action that accomplishes '" + task.kind +
                         "' (kinds: " + join_names(kinds) + suggestion(task.kind, kinds) + ")");
      continue;
    }
    bool undeclared = false;
    for (const auto& [name, value] : task.params) {
      if (declared.count(name) != 0) continue;
      undeclared = true;
      problems.push_back(at + "/params/" + name + ": no action that accomplishes '" + task.kind +
                         "' declares this parameter (parameters: " + join_names(declared) + suggestion(name, declared) + ")");
    }
    if (undeclared) continue;
    if (auto why = refused_by_all(task, capable)) problems.push_back(at + "/params: " + *why);
  }
  return problems;
}

}  // namespace comutar
