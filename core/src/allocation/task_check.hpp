// A scenario's tasks checked against the robots that would bid for them, before anything runs:
// some robot must have an action that accomplishes each task's kind, every task parameter must
// be declared by such an action, and at least one of them must accept the task (its
// parameters typed and in range, and its `configure` content with them).
#pragma once

#include <string>
#include <vector>

#include "manifest/manifest.hpp"
#include "robot/robot.hpp"

namespace comutar {

// Every problem, each as "/tasks/<i>/...: why". Each instance tried is configured back to its
// robot manifest's parameters afterwards.
std::vector<std::string> check_tasks(const std::vector<TaskEntry>& tasks, const std::vector<Robot*>& robots);

}  // namespace comutar
