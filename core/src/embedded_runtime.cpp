#include "embedded_runtime.hpp"

#include <algorithm>
#include <cstdio>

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

std::vector<TaskEntry> EmbeddedRuntime::tasks_in_time_order() const {
  std::vector<TaskEntry> out = scenario_.tasks;
  std::stable_sort(out.begin(), out.end(), [](const TaskEntry& a, const TaskEntry& b) { return a.at < b.at; });
  return out;
}

namespace {

std::string fmt(double v, int digits = 1) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

void EmbeddedRuntime::allocate(TaskRecord& r, Time t, std::vector<std::string>& log) {
  // Once every robot has given the task up, they may all try again.
  if (!r.gave_up.empty() && r.gave_up.size() >= robots_.size()) r.gave_up.clear();
  std::set<std::string> excluded = r.gave_up;
  if (!scenario_.supervision.multitask) {
    for (const TaskRecord& other : records_) {
      if (&other != &r && other.state == TaskRecord::State::kRunning && other.holder) excluded.insert(other.holder->bidder);
    }
  }
  auto out = auctioneer_->run(r.spec, t, excluded);
  std::string line = "t=" + fmt(t) + " auction " + r.spec.id + " (" + r.spec.kind + "): ";
  if (!out) {
    line += "refused (" + out.error().message() + ")";
    r.state = TaskRecord::State::kPending;
  } else if (!out->winner) {
    std::string why;
    for (const auto& w : out->refusals) why += " (" + w + ")";
    r.state = TaskRecord::State::kPending;
    r.next_try = t + 1.0;
    if (why == r.last_refusal) return;  // retried every second; said once
    r.last_refusal = why;
    line += "no bid" + why + "; retried every second";
  } else {
    line += "won by " + out->winner->bidder + "/" + out->winner->instance + " at cost " + fmt(out->winner->cost, 2) + ", " +
            std::to_string(out->bids.size()) + " bid(s), " + std::to_string(out->messages) + " messages, coalition";
    for (const auto& m : out->winner->coalition) line += " " + m;
    r.state = TaskRecord::State::kRunning;
    r.holder = out->winner;
    r.progress = 0.0;
    r.improved_at = t;
    r.last_refusal.clear();
    ++r.allocations;
  }
  r.next_try = t + 1.0;
  log.push_back(line);
}

void EmbeddedRuntime::reauction(TaskRecord& r, Time t, std::vector<std::string>& log) {
  auctioneer_->release(r.spec.id, t);
  r.holder.reset();
  allocate(r, t, log);
}

std::vector<std::string> EmbeddedRuntime::tick_tasks(Time t) {
  std::vector<std::string> log;
  if (!records_ready_) {
    for (const TaskEntry& e : tasks_in_time_order()) {
      TaskRecord r;
      r.spec = TaskSpec{e.id, e.kind, Parameters(e.params)};
      r.inserted = e.at;
      records_.push_back(std::move(r));
    }
    records_ready_ = true;
  }
  // Robots come and go: one joins the market at its join_at; one leaving stops cleanly, and
  // every task with a member on it is re-auctioned among those still there.
  for (std::size_t i = 0; i < scenario_.robots.size(); ++i) {
    const RobotPlacement& place = scenario_.robots[i];
    const std::string& id = place.robot.id;
    if (joined_.count(id) == 0 && place.join_at <= t + 1e-9) {
      joined_.insert(id);
      market_.add(participants_[i].get());
      if (place.join_at > 0) log.push_back("t=" + fmt(t) + " robot " + id + " joined");
    }
    if (left_.count(id) == 0 && place.leave_at && *place.leave_at <= t + 1e-9) {
      left_.insert(id);
      market_.remove(id);
      log.push_back("t=" + fmt(t) + " robot " + id + " leaves");
      for (TaskRecord& r : records_) {
        if (r.state != TaskRecord::State::kRunning || !r.holder) continue;
        const bool member = std::any_of(r.holder->coalition.begin(), r.holder->coalition.end(),
                                        [&](const std::string& m) { return m.rfind(id + "/", 0) == 0; });
        if (!member) continue;
        Robot* winner = this->robot(r.holder->bidder);
        if (winner != nullptr) r.spec.params = winner->remaining(r.holder->instance, r.spec);
        participants_[i]->release_task(r.spec.id, t);  // it is off the market: release it by hand
        log.push_back("t=" + fmt(t) + " task " + r.spec.id + ": a member left; what remains is re-auctioned");
        reauction(r, t, log);
      }
      robots_[i]->shutdown(t);
    }
  }
  const SupervisionSpec& sv = scenario_.supervision;
  for (TaskRecord& r : records_) {
    using State = TaskRecord::State;
    if (r.state == State::kWaiting && r.inserted <= t + 1e-9) allocate(r, t, log);
    if (r.state == State::kPending && t + 1e-9 >= r.next_try) allocate(r, t, log);
    if (r.state != State::kRunning || !r.holder) continue;
    // A member that stopped: failed or silent for longer than stale_after.
    std::string broken;
    for (const std::string& member : r.holder->coalition) {
      const auto slash = member.find('/');
      Robot* robot = this->robot(member.substr(0, slash));
      const std::string inst = member.substr(slash + 1);
      if (robot == nullptr) {
        broken = member + " is gone";
        break;
      }
      auto st = robot->state(inst);
      const ActionState state = st ? *st : ActionState::kFailed;
      if (state == ActionState::kFailed) {
        broken = member + " failed (" + robot->last_error(inst) + ")";
        break;
      }
      if (state != ActionState::kActive || robot->manifest_of(inst)->outputs.empty()) continue;
      const double since = robot->active_since(inst).value_or(t);
      const double last = std::max(since, robot->last_output(inst).value_or(since));
      if (t - last > sv.stale_after) {
        broken = member + " stopped producing (nothing for " + fmt(t - last) + " s)";
        (void)robot->fail(inst, "produced nothing for " + fmt(t - last) + " s", t);
        break;
      }
    }
    if (!broken.empty()) {
      log.push_back("t=" + fmt(t) + " task " + r.spec.id + ": " + broken + "; the coalition re-forms");
      reauction(r, t, log);
      continue;
    }
    Robot* winner = this->robot(r.holder->bidder);
    const double p = winner->progress(r.holder->instance);
    if (p >= 1.0 - 1e-9) {
      r.state = State::kCompleted;
      r.completed_at = t;
      r.progress = 1.0;
      log.push_back("t=" + fmt(t) + " task " + r.spec.id + " completed by " + r.holder->bidder + "/" + r.holder->instance);
      auctioneer_->release(r.spec.id, t);
      continue;
    }
    if (p > r.progress + sv.min_progress) {
      r.progress = p;
      r.improved_at = t;
    } else if (sv.give_up_after > 0 && t - r.improved_at > sv.give_up_after) {
      const Parameters rest = winner->remaining(r.holder->instance, r.spec);
      log.push_back("t=" + fmt(t) + " task " + r.spec.id + ": " + r.holder->bidder + " made no progress for " +
                    fmt(t - r.improved_at) + " s at " + fmt(100 * p, 0) + "%; it gives the task up for re-auction");
      r.gave_up.insert(r.holder->bidder);
      r.spec.params = rest;
      reauction(r, t, log);
    }
  }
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
  ScriptEvent ev;
  ev.step = step;
  Robot* r = robot(step.robot);
  if (r == nullptr) {
    ev.error = "no robot '" + step.robot + "'";
  } else if (step.op == ScriptOp::kRelease) {
    Status s = r->release(step.action, step.at);
    ev.ok = s.ok();
    if (!s.ok()) ev.error = s.message();
  } else {
    ev.admission = r->can_admit(step.action, step.at);
    if (ev.admission.admitted()) {
      Status s = step.op == ScriptOp::kActivate ? r->activate(step.action, step.at) : r->admit(step.action, step.at).status();
      ev.ok = s.ok();
      if (!s.ok()) ev.error = s.message();
    }
  }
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
