#include "robot/robot.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <spdlog/spdlog.h>

#include "model/format.hpp"
#include "robot/robot_internal.hpp"

namespace comutar {

const char* to_string(ActionState state) noexcept {
  switch (state) {
    case ActionState::kIdle: return "idle";
    case ActionState::kAdmitted: return "admitted";
    case ActionState::kActive: return "active";
    case ActionState::kFailed: return "failed";
  }
  return "unknown";
}

Robot::Robot(RobotManifest manifest, ResourceDirectory& directory, Devices devices)
    : manifest_(std::move(manifest)), directory_(directory), devices_(devices), ledger_(manifest_.id) {}

Robot::~Robot() { shutdown(now_); }

void Robot::shutdown(Time t) {
  now_ = t;
  for (auto& inst : instances_) {
    if (inst->admitted()) free_instance(*inst, t);
  }
}

Result<std::unique_ptr<Robot>> Robot::compose(const RobotManifest& manifest, const Catalog& catalog,
                                              ResourceDirectory& directory, Devices devices) {
  std::vector<ManifestIssue> issues = check_against_catalog(manifest, catalog);
  auto fail = [&]() -> Error {
    std::string text = "robot '" + manifest.id + "' cannot be composed:";
    for (const auto& i : issues) text += "\n  " + i.to_string();
    return Error(ErrorCode::kInvalidArgument, text);
  };
  if (!issues.empty()) return fail();

  std::unique_ptr<Robot> robot(new Robot(manifest, directory, devices));
  robot->catalog_ = &catalog;
  for (const ResourceSpec& r : manifest.resources) {
    auto kind = catalog.kinds().find(r.kind);
    auto cap = kind->capacity_from(r.capacity);
    Status s = cap ? robot->ledger_.add_resource(r.name, kind, *cap) : cap.status();
    if (!s.ok()) issues.push_back({manifest.source.string(), "/resources/" + r.name, s.message()});
  }
  for (std::size_t i = 0; i < manifest.actions.size(); ++i) {
    const ActionInstanceSpec& spec = manifest.actions[i];
    const std::string path = "/actions/" + std::to_string(i);
    const ActionFactory* f = catalog.find_action(spec.action);
    auto inst = std::make_unique<Instance>();
    inst->name = spec.name;
    inst->holder = manifest.id + "/" + spec.name;
    inst->manifest = f->manifest;
    std::map<std::string, ParamValue, std::less<>> values;
    for (const ParamSpec& p : f->manifest.params) values[p.name] = p.default_value;
    for (const auto& [k, v] : spec.params) {
      // An integer given for a number parameter is stored as a number.
      const ParamSpec* p = f->manifest.find_param(k);
      if (p->type == ParamType::kDouble && std::holds_alternative<std::int64_t>(v)) {
        values[k] = static_cast<double>(std::get<std::int64_t>(v));
      } else {
        values[k] = v;
      }
    }
    inst->params = Parameters(std::move(values));
    inst->base_params = inst->params;
    auto created = catalog.create(spec.action);
    if (!created) {
      issues.push_back({manifest.source.string(), path, created.error().message()});
      continue;
    }
    inst->action = std::move(*created);
    inst->ctx = std::make_unique<Context>(*robot, *inst);
    Instance& created_inst = *inst;
    Status configured = guarded(created_inst.holder, "configure", [&] { return created_inst.action->configure(*created_inst.ctx); });
    if (!configured.ok()) {
      issues.push_back({manifest.source.string(), path, spec.name + ": " + configured.message()});
      continue;
    }
    robot->instances_.push_back(std::move(inst));
  }
  if (!issues.empty()) return fail();
  return robot;
}

Robot::Instance* Robot::find(std::string_view name) {
  for (auto& i : instances_) {
    if (i->name == name) return i.get();
  }
  return nullptr;
}

const Robot::Instance* Robot::find(std::string_view name) const {
  for (const auto& i : instances_) {
    if (i->name == name) return i.get();
  }
  return nullptr;
}

std::vector<std::string> Robot::instances() const {
  std::vector<std::string> out;
  for (const auto& i : instances_) out.push_back(i->name);
  return out;
}

Result<ActionState> Robot::state(std::string_view instance) const {
  const Instance* i = find(instance);
  if (i == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  return i->state;
}

std::string Robot::last_error(std::string_view instance) const {
  const Instance* i = find(instance);
  return i == nullptr ? std::string() : i->last_error;
}

const ActionManifest* Robot::manifest_of(std::string_view instance) const {
  const Instance* i = find(instance);
  return i == nullptr ? nullptr : &i->manifest;
}

double Robot::progress(std::string_view instance) const {
  const Instance* i = find(instance);
  if (i == nullptr) return 0.0;
  double p = 0.0;
  (void)guarded(i->holder, "progress", [&] {
    p = i->action->progress();
    return Status();
  });
  return std::isfinite(p) ? std::clamp(p, 0.0, 1.0) : 0.0;
}

std::optional<Sample> Robot::latest(std::string_view instance, std::string_view port) const {
  const Instance* i = find(instance);
  if (i == nullptr) return std::nullopt;
  auto it = i->outputs.find(std::string(port));
  if (it == i->outputs.end()) return std::nullopt;
  return it->second;
}


Status Robot::release(std::string_view instance, Time t) {
  now_ = t;
  Instance* inst = find(instance);
  if (inst == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  inst->requested = false;
  if (!inst->needed_by.empty()) return {};  // still feeding an admitted consumer
  free_instance(*inst, t);
  return {};
}

Status Robot::fail(std::string_view instance, const std::string& reason, Time t) {
  now_ = t;
  Instance* inst = find(instance);
  if (inst == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  spdlog::warn("[{}] failed at t={}: {}", inst->holder, t, reason);
  // Its consumers lose it: they are released too (their coalition has to re-form).
  for (auto& other : instances_) {
    if (other.get() == inst) continue;
    for (const auto& [port, src] : other->inputs) {
      if (src.first == inst->name && other->admitted()) {
        other->last_error = "its producer " + inst->name + " failed";
        break;
      }
    }
  }
  inst->needed_by.clear();
  inst->requested = false;
  free_instance(*inst, t);
  inst->outputs.clear();  // nothing it produced before stands for it now
  inst->state = ActionState::kFailed;
  inst->last_error = reason;
  return {};
}

Status Robot::recover(std::string_view instance) {
  Instance* inst = find(instance);
  if (inst == nullptr) return Error(ErrorCode::kNotFound, "no action instance '" + std::string(instance) + "'");
  if (inst->state != ActionState::kFailed) {
    return Error(ErrorCode::kFailedPrecondition, std::string(instance) + " is " + to_string(inst->state) + ", not failed");
  }
  inst->state = ActionState::kIdle;
  return {};
}

Parameters Robot::remaining(std::string_view instance, const TaskSpec& task) const {
  const Instance* inst = find(instance);
  if (inst == nullptr) return task.params;
  std::map<std::string, ParamValue, std::less<>> out = task.params.values();
  (void)guarded(inst->holder, "remaining", [&] {
    out = inst->action->remaining(task);
    return Status();
  });
  return Parameters(std::move(out));
}

std::optional<Time> Robot::last_output(std::string_view instance) const {
  const Instance* inst = find(instance);
  if (inst == nullptr) return std::nullopt;
  std::optional<Time> newest;
  for (const auto& [port, sample] : inst->outputs) {
    if (!newest || sample.stamp() > *newest) newest = sample.stamp();
  }
  return newest;
}

std::optional<Time> Robot::active_since(std::string_view instance) const {
  const Instance* inst = find(instance);
  if (inst == nullptr || inst->state != ActionState::kActive) return std::nullopt;
  return inst->active_since;
}

void Robot::step(Time t) {
  now_ = t;
  for (Instance* inst : activation_order()) {
    if (inst->state != ActionState::kActive || inst->held) continue;
    Status s = guarded(inst->holder, "step", [&] { return inst->action->step(*inst->ctx); });
    if (s.ok()) continue;
    spdlog::error("[{}] stopped at t={}: {}", inst->holder, t, s.message());
    inst->last_error = s.message();
    free_instance(*inst, t);
    inst->state = ActionState::kFailed;
  }
  // Motion control runs once per control period (the dynamic window is what the accelerations
  // reach in that time); between two, the drive keeps its command.
  if (feasibility_ && (last_motion_.t == 0.0 || t - last_motion_.t >= motion_.window.control_period - 1e-9)) control(t);
}

void Robot::hold_still(const std::vector<std::string>& instances, bool held) {
  for (const std::string& name : instances) {
    if (Instance* inst = find(name); inst != nullptr && inst->admitted()) inst->held = held;
  }
}

bool Robot::holds_still() const {
  return std::any_of(instances_.begin(), instances_.end(), [](const auto& inst) { return inst->held; });
}

void Robot::enable_motion(MotionSettings settings) {
  motion_ = std::move(settings);
  feasibility_ = std::make_unique<PositionFeasibility>(motion_.footprint_radius, motion_.safety_margin);
  feasibility_->set_obstacles(motion_.map);
}

ScriptEvent apply_script_step(Robot& robot, const ScriptStep& step) {
  ScriptEvent ev;
  ev.step = step;
  if (step.op == ScriptOp::kRelease) {
    Status s = robot.release(step.action, step.at);
    ev.ok = s.ok();
    if (!s.ok()) ev.error = s.message();
    return ev;
  }
  ev.admission = robot.can_admit(step.action, step.at);
  if (ev.admission.admitted()) {
    Status s = step.op == ScriptOp::kActivate ? robot.activate(step.action, step.at)
                                              : robot.admit(step.action, step.at).status();
    ev.ok = s.ok();
    if (!s.ok()) ev.error = s.message();
  }
  return ev;
}

std::string describe(const ScriptEvent& event) {
  std::string line = "t=" + format_fixed(event.step.at, 1) + " " + to_string(event.step.op) + " " + event.step.robot + "/" +
                     event.step.action + ": " + (event.ok ? "ok" : "refused");
  for (const auto& r : event.admission.refusals) line += " (" + r + ")";
  if (!event.error.empty()) line += " (" + event.error + ")";
  return line;
}

}  // namespace comutar
