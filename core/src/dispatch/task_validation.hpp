// A submitted task checked against the robots on the domain, as they announce themselves: some
// robot must have an action that accomplishes its kind, and every parameter must be one such an
// action declares, of its type and in its range for at least one of them. What needs the
// plugin's own code (its configure) is left to the auction, which refuses with a reason.
#pragma once

#include <string>
#include <vector>

#include "dataplane/data_plane.hpp"
#include "manifest/manifest.hpp"

namespace comutar {

// Every problem as "<JSON path>: why" ("/params/goal_x: 40 is above the maximum 10"); none when
// the task may be stored. With no robot on the domain there is nothing to check against: none.
std::vector<std::string> check_task(const TaskEntry& task, const std::vector<RobotPresence>& robots);

}  // namespace comutar
