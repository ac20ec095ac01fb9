#include "embedded/embedded_runtime.hpp"

#include <algorithm>

#include "allocation/task_check.hpp"
#include "model/format.hpp"

namespace comutar {

Result<std::unique_ptr<EmbeddedRuntime>> EmbeddedRuntime::create(const ScenarioManifest& scenario,
                                                                  PluginLoader& loader, const Catalog& catalog,
                                                                  const DeviceProvider& devices) {
  std::unique_ptr<EmbeddedRuntime> rt(new EmbeddedRuntime(scenario));
  std::vector<std::string> problems;
  for (const ResourceSpec& r : scenario.environment) {
    auto kind = catalog.kinds().find(r.kind);
    if (!kind) {
      problems.push_back("/environment/resources/" + r.name + "/kind: unknown resource kind '" + r.kind + "'");
      continue;
    }
    auto cap = kind->capacity_from(r.capacity);
    Status s = cap ? rt->environment_.add_resource(r.name, kind, *cap) : cap.status();
    if (!s.ok()) problems.push_back("/environment/resources/" + r.name + ": " + s.message());
  }
  // Load every robot's plugins before composing any robot, so that all actions are known.
  for (const RobotPlacement& place : scenario.robots) {
    if (const auto untrusted = untrusted_plugin_paths(place.robot, loader); !untrusted.empty()) {
      for (const auto& issue : untrusted) problems.push_back(issue.to_string());
      continue;
    }
    for (const auto& dir : plugin_search_paths(place.robot)) loader.add_search_path(dir);
    for (const std::string& plugin : place.robot.plugins) {
      auto info = loader.load(plugin);
      if (!info) problems.push_back("robot " + place.robot.id + ": " + info.error().message());
    }
  }
  if (problems.empty()) {
    for (const RobotPlacement& place : scenario.robots) {
      auto robot = Robot::compose(place.robot, catalog, *rt, devices ? devices(place) : Devices{});
      if (!robot) {
        problems.push_back(robot.error().message());
      } else {
        rt->robots_.push_back(std::move(*robot));
      }
    }
  }
  if (problems.empty()) {  // every task must find an action that accepts it
    std::vector<Robot*> robots;
    for (const auto& r : rt->robots_) robots.push_back(r.get());
    for (std::string& p : check_tasks(scenario.tasks, robots)) problems.push_back(std::move(p));
  }
  if (!problems.empty()) {
    std::string text = "scenario '" + scenario.name + "' cannot start:";
    for (const auto& p : problems) text += "\n  " + p;
    return Error(ErrorCode::kInvalidArgument, text);
  }
  for (std::size_t i = 0; i < rt->robots_.size(); ++i) {
    rt->participants_.push_back(std::make_unique<AuctionParticipant>(*rt->robots_[i]));
    if (scenario.robots[i].join_at <= 0) {  // the others join in tick_tasks at their time
      rt->market_.add(rt->participants_.back().get());
      rt->joined_.insert(scenario.robots[i].robot.id);
    }
  }
  rt->auctioneer_ = std::make_unique<Auctioneer>(rt->market_);
  return rt;
}

// The embedded mode's view of a coalition: the robots themselves.
class EmbeddedRuntime::Observer final : public TaskObserver {
 public:
  explicit Observer(EmbeddedRuntime& rt) : rt_(rt) {}
  Status intact(const Bid& holder, Time t, double stale_after) override {
    auto broken = [](std::string why) { return Status(Error(ErrorCode::kFailedPrecondition, std::move(why))); };
    for (const std::string& member : holder.coalition) {
      const std::string who = robot_of(member);
      Robot* robot = rt_.robot(who);
      const std::string inst = member.substr(who.size() + 1);
      if (robot == nullptr) return broken(member + " is gone");
      auto st = robot->state(inst);
      const ActionState state = st ? *st : ActionState::kFailed;
      if (state == ActionState::kFailed) return broken(member + " failed (" + robot->last_error(inst) + ")");
      if (auto why = robot->fail_if_silent(inst, t, stale_after)) return broken(member + " stopped producing (" + *why + ")");
    }
    return {};
  }
  std::optional<double> progress(const Bid& holder, Time) override {
    Robot* winner = rt_.robot(holder.bidder);
    if (winner == nullptr) return std::nullopt;
    return winner->progress(holder.instance);
  }
  Parameters remaining(const Bid& holder, const TaskSpec& task) override {
    Robot* winner = rt_.robot(holder.bidder);
    return winner != nullptr ? winner->remaining(holder.instance, task) : task.params;
  }
  std::size_t robots() const override { return rt_.robots_.size(); }

 private:
  EmbeddedRuntime& rt_;
};

std::vector<std::string> EmbeddedRuntime::tick_tasks(Time t) {
  std::vector<std::string> log;
  if (!supervisor_) {
    observer_ = std::make_unique<Observer>(*this);
    supervisor_ = std::make_unique<TaskSupervisor>(*auctioneer_, *observer_, scenario_.tasks, scenario_.supervision);
  }
  // Robots come and go: one joins the market at its join_at; one leaving stops cleanly, and
  // every task with a member on it is re-auctioned among those still there.
  for (std::size_t i = 0; i < scenario_.robots.size(); ++i) {
    const RobotPlacement& place = scenario_.robots[i];
    const std::string& id = place.robot.id;
    if (joined_.count(id) == 0 && place.join_at <= t + 1e-9) {
      joined_.insert(id);
      market_.add(participants_[i].get());
      if (place.join_at > 0) log.push_back("t=" + format_fixed(t) + " robot " + id + " joined");
    }
    if (left_.count(id) == 0 && place.leave_at && *place.leave_at <= t + 1e-9) {
      left_.insert(id);
      market_.remove(id);
      log.push_back("t=" + format_fixed(t) + " robot " + id + " leaves");
      // It is off the market: what it holds is released by hand.
      for (std::string& line : supervisor_->robot_leaves(id, t, [&](const std::string& task) {
             participants_[i]->release_task(task, t);
           })) {
        log.push_back(std::move(line));
      }
      robots_[i]->shutdown(t);
    }
  }
  for (std::string& line : supervisor_->tick(t)) log.push_back(std::move(line));
  return log;
}

EmbeddedRuntime::~EmbeddedRuntime() {
  // Every robot lets go of what it holds anywhere before any ledger disappears.
  for (auto& r : robots_) r->shutdown(scenario_.duration);
}

ResourceLedger* EmbeddedRuntime::ledger_of_robot(std::string_view robot_id) {
  Robot* r = robot(robot_id);
  return r == nullptr ? nullptr : &r->ledger();
}

Robot* EmbeddedRuntime::robot(std::string_view id) {
  for (auto& r : robots_) {
    if (r->id() == id) return r.get();
  }
  return nullptr;
}

std::vector<std::pair<std::string, std::string>> EmbeddedRuntime::capable_of(std::string_view kind) const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& r : robots_) {
    for (const auto& inst : r->instances()) {
      const ActionManifest* m = r->manifest_of(inst);
      if (m != nullptr && std::find(m->tasks.begin(), m->tasks.end(), kind) != m->tasks.end()) {
        out.emplace_back(r->id(), inst);
      }
    }
  }
  return out;
}

ScriptEvent EmbeddedRuntime::apply(const ScriptStep& step) {
  Robot* r = robot(step.robot);
  if (r != nullptr) return apply_script_step(*r, step);
  ScriptEvent ev;
  ev.step = step;
  ev.error = "no robot '" + step.robot + "'";
  return ev;
}

std::vector<ScriptStep> EmbeddedRuntime::script_in_time_order() const {
  std::vector<ScriptStep> steps = scenario_.script;
  std::stable_sort(steps.begin(), steps.end(), [](const ScriptStep& a, const ScriptStep& b) { return a.at < b.at; });
  return steps;
}

std::vector<ScriptEvent> EmbeddedRuntime::run_script(const std::function<void(const ScriptEvent&)>& on_event) {
  std::vector<ScriptEvent> events;
  for (const ScriptStep& step : script_in_time_order()) {
    ScriptEvent ev = apply(step);
    if (on_event) on_event(ev);
    events.push_back(std::move(ev));
  }
  return events;
}

}  // namespace comutar
