// A scenario script's steps for one robot of a distributed run (`comutar robot --script`,
// `comutar fleet --script`): admit, activate, release, at their times counted from the robot's
// first tick.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "distributed/robot_node.hpp"

namespace comutar::simhost {

class RobotScript {
 public:
  // The steps of `scenario`'s script for the node's robot, in time order; an error when the file
  // is not a scenario, or a step names an action the robot does not have. No file: no steps.
  static Result<RobotScript> load(const std::filesystem::path& scenario, RobotNode& node);
  // Applies every step due `elapsed` seconds after the first tick, at time t, saying what each did.
  void run_due(RobotNode& node, double elapsed, double t, const std::function<void(const std::string&)>& say);

 private:
  std::vector<ScriptStep> steps_;
  std::size_t next_ = 0;
};

}  // namespace comutar::simhost
