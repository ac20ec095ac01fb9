#include "simhost/robot_script.hpp"

#include <algorithm>

namespace comutar::simhost {

Result<RobotScript> RobotScript::load(const std::filesystem::path& scenario, RobotNode& node) {
  RobotScript script;
  if (scenario.empty()) return script;
  auto loaded = load_scenario_manifest(scenario);
  if (!loaded.ok()) {
    std::string text = scenario.string() + ": not a scenario";
    for (const auto& e : loaded.errors) text += "\nerror: " + e.to_string();
    return Error(ErrorCode::kInvalidArgument, text);
  }
  const std::string& id = node.robot().id();
  for (const ScriptStep& step : loaded.value->script) {
    if (step.robot != id) continue;
    if (node.robot().manifest_of(step.action) == nullptr) {
      return Error(ErrorCode::kInvalidArgument, scenario.string() + ": the script " + to_string(step.op) + "s '" +
                                                    step.action + "', which robot " + id + " does not have");
    }
    script.steps_.push_back(step);
  }
  std::stable_sort(script.steps_.begin(), script.steps_.end(), [](const ScriptStep& a, const ScriptStep& b) { return a.at < b.at; });
  return script;
}

void RobotScript::run_due(RobotNode& node, double elapsed, double t, const std::function<void(const std::string&)>& say) {
  while (next_ < steps_.size() && steps_[next_].at <= elapsed + 1e-9) {
    ScriptStep step = steps_[next_++];
    step.at = t;
    say(describe(node.apply(step)));
  }
}

}  // namespace comutar::simhost
