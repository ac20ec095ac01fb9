#include "robot.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <spdlog/spdlog.h>

#include "format.hpp"

namespace comutar {

namespace {

// Runs a plugin hook; an exception it throws becomes a kPluginError naming the hook.
template <class Fn>
Status guarded(const char* hook, Fn&& fn) {
  try {
    return fn();
  } catch (const std::exception& e) {
    return Error(ErrorCode::kPluginError, std::string(hook) + " threw: " + e.what());
  } catch (...) {
    return Error(ErrorCode::kPluginError, std::string(hook) + " threw a non-standard exception");
  }
}

}  // namespace

// A port of type * takes its instance's "type" parameter when the action declares one (the
// paper's export/import data: the same action for any information type).
std::string resolved_type(const ActionManifest& manifest, const Parameters& params, const Port& port) {
  if (port.type != kAnyType) return port.type;
  const ParamSpec* spec = manifest.find_param("type");
  if (spec == nullptr || spec->type != ParamType::kString || !params.has("type")) return port.type;
  return params.text("type");
}

// Can this instance produce for actions on its own robot? Not when it failed, nor when its
// action declares a flag "remote_only" that is set (export_data feeds teammates only).
bool serves_locally(const ActionManifest& manifest, const Parameters& params, ActionState state) {
  if (state == ActionState::kFailed) return false;
  const ParamSpec* spec = manifest.find_param("remote_only");
  return spec == nullptr || spec->type != ParamType::kBool || !params.flag("remote_only");
}

const char* to_string(ActionState state) noexcept {
  switch (state) {
    case ActionState::kIdle: return "idle";
    case ActionState::kAdmitted: return "admitted";
    case ActionState::kActive: return "active";
    case ActionState::kFailed: return "failed";
  }
  return "unknown";
}

struct Robot::Instance {
  std::string name;
  std::string holder;  // "<robot>/<instance>", the name its reservations go by
  ActionManifest manifest;
  Parameters params;
  Parameters base_params;  // from the robot manifest, before any task's
  std::shared_ptr<Action> action;
  std::unique_ptr<Context> ctx;
  ActionState state = ActionState::kIdle;
  bool requested = false;             // admitted for its own sake, not only as a producer
  std::set<std::string> needed_by;    // admitted consumers of its outputs
  std::map<std::string, std::pair<std::string, std::string>> inputs;  // port -> (producer, port)
  std::map<std::string, std::shared_ptr<InputFeed>> feeds;            // port -> feed from outside
  std::map<std::string, Sample> outputs;                              // port -> latest sample
  std::set<DemandTarget*> reserved_on;
  std::string last_error;
  std::uint64_t admitted_seq = 0;
  Time active_since = 0.0;

  bool admitted() const { return state == ActionState::kAdmitted || state == ActionState::kActive; }
};

class Robot::Context final : public ActionContext {
 public:
  Context(Robot& robot, Instance& inst) : robot_(robot), inst_(inst) {}
  Time now() const override { return robot_.now_; }
  const std::string& robot_id() const override { return robot_.id(); }
  const std::string& instance_name() const override { return inst_.name; }
  const Parameters& params() const override { return inst_.params; }
  std::optional<Sample> input(std::string_view port) const override {
    if (auto f = inst_.feeds.find(std::string(port)); f != inst_.feeds.end()) {
      auto sample = f->second->latest();
      if (!sample) return std::nullopt;
      for (const Port& p : inst_.manifest.inputs) {
        const std::string type = resolved_type(inst_.manifest, inst_.params, p);
        if (p.name == port && type != kAnyType && type != sample->type()) return std::nullopt;  // wrong type: unusable
      }
      return sample;
    }
    auto it = inst_.inputs.find(std::string(port));
    if (it == inst_.inputs.end()) return std::nullopt;
    const Instance* producer = robot_.find(it->second.first);
    if (producer == nullptr) return std::nullopt;
    auto s = producer->outputs.find(it->second.second);
    if (s == producer->outputs.end()) return std::nullopt;
    return s->second;
  }
  Status output(std::string_view port, Sample sample) override {
    const Port* decl = nullptr;
    for (const Port& p : inst_.manifest.outputs) {
      if (p.name == port) decl = &p;
    }
    if (decl == nullptr) {
      return Error(ErrorCode::kInvalidArgument, inst_.name + " has no output port '" + std::string(port) + "'");
    }
    const std::string type = resolved_type(inst_.manifest, inst_.params, *decl);
    if (type != kAnyType && type != sample.type()) {
      return Error(ErrorCode::kInvalidArgument, inst_.name + ": output '" + decl->name + "' carries " + type +
                                                    ", not " + sample.type());
    }
    inst_.outputs[decl->name] = std::move(sample);
    return {};
  }
  std::vector<ResourceUsage> resources() const override { return robot_.ledger_.usage(robot_.now_); }
  Devices& devices() override { return robot_.devices_; }
  void log(LogLevel level, std::string_view message) override {
    const auto lvl = level == LogLevel::kDebug  ? spdlog::level::debug
                     : level == LogLevel::kInfo ? spdlog::level::info
                     : level == LogLevel::kWarn ? spdlog::level::warn
                                                : spdlog::level::err;
    spdlog::log(lvl, "[{}] {}", inst_.holder, message);
  }

 private:
  Robot& robot_;
  Instance& inst_;
};

struct Robot::Plan {
  std::vector<Instance*> order;  // instances to admit, producers before consumers
  // (consumer, port) -> (producer, producer port), for the instances in `order`
  std::vector<std::pair<std::pair<Instance*, std::string>, std::pair<Instance*, std::string>>> links;
  bool contains(const Instance* i) const { return std::find(order.begin(), order.end(), i) != order.end(); }
};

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
    Status configured = guarded("configure", [&] { return created_inst.action->configure(*created_inst.ctx); });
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
  (void)guarded("progress", [&] {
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

Status Robot::plan_chain(Instance& inst, Plan& plan, std::set<std::string>& visiting, Time t) {
  if (inst.admitted() || plan.contains(&inst)) return {};
  if (!visiting.insert(inst.name).second) {
    return Error(ErrorCode::kFailedPrecondition, "cyclic input dependency through '" + inst.name + "'");
  }
  for (const Port& in : inst.manifest.inputs) {
    if (inst.feeds.count(in.name) != 0) continue;  // fed from another robot
    const std::string in_type = resolved_type(inst.manifest, inst.params, in);
    if (in_type == kAnyType) {
      return Error(ErrorCode::kFailedPrecondition, inst.name + ": input '" + in.name +
                                                       "' accepts any type and needs a query to say which");
    }
    // Candidates on this robot that output the type: already running ones first.
    std::vector<std::pair<Instance*, std::string>> candidates;
    for (auto& other : instances_) {
      if (other.get() == &inst || !serves_locally(other->manifest, other->params, other->state)) continue;
      for (const Port& out : other->manifest.outputs) {
        if (resolved_type(other->manifest, other->params, out) == in_type) candidates.emplace_back(other.get(), out.name);
      }
    }
    std::stable_sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) {
      return (a.first->admitted() || plan.contains(a.first)) > (b.first->admitted() || plan.contains(b.first));
    });
    // Prefer a producer whose chain also fits the resources now; otherwise keep the first one
    // that can be connected, so that the refusal explains the resource that does not fit.
    std::string why;
    bool connected = false;
    std::optional<Plan> fallback;
    for (auto& [producer, port] : candidates) {
      Plan attempt = plan;
      Status s = plan_chain(*producer, attempt, visiting, t);
      if (!s.ok()) {
        why += "; " + producer->name + ": " + s.message();
        continue;
      }
      attempt.links.push_back({{&inst, in.name}, {producer, port}});
      if (admissible(attempt, t)) {
        plan = std::move(attempt);
        connected = true;
        break;
      }
      if (!fallback) fallback = std::move(attempt);
    }
    if (!connected && fallback) {
      plan = std::move(*fallback);
      connected = true;
    }
    if (!connected) {
      visiting.erase(inst.name);
      return Error(ErrorCode::kFailedPrecondition, "input '" + in.name + "' (" + in_type + ") of '" + inst.name +
                                                       "' has no producer on robot " + id() + why);
    }
  }
  visiting.erase(inst.name);
  plan.order.push_back(&inst);
  return {};
}

Status Robot::build_plan(std::string_view instance, Plan& plan, Time t) {
  Instance* inst = find(instance);
  if (inst == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  std::set<std::string> visiting;
  return plan_chain(*inst, plan, visiting, t);
}

bool Robot::admissible(const Plan& plan, Time t) {
  auto demands = demands_of(plan, t);
  if (!demands) return false;
  for (const auto& [ledger, ds] : *demands) {
    if (!ledger->check(ds, t).admitted()) return false;
  }
  return true;
}

Result<std::map<DemandTarget*, std::vector<Demand>>> Robot::demands_of(const Plan& plan, Time t) {
  now_ = t;
  std::map<DemandTarget*, std::vector<Demand>> out;
  for (Instance* inst : plan.order) {
    std::vector<ConstraintFunction> phis;
    Status got = guarded("constraints()", [&] {
      phis = inst->action->constraints(*inst->ctx);
      return Status();
    });
    if (!got.ok()) return Error(got.error().code(), inst->holder + ": " + got.message());
    for (ConstraintFunction& phi : phis) {
      const ResourceRef& ref = phi.target();
      const bool declared = std::any_of(inst->manifest.constraints.begin(), inst->manifest.constraints.end(),
                                        [&](const ConstraintDecl& d) {
                                          return d.owner == ref.owner && d.resource == ref.resource && d.kind == phi.kind();
                                        });
      if (!declared) {
        return Error(ErrorCode::kPluginError, inst->holder + " returned a constraint on " + ref.describe() + " (" +
                                                  phi.kind() + ") that its manifest does not declare");
      }
      DemandTarget* ledger = nullptr;
      switch (ref.owner) {
        case ResourceOwner::kSelf: ledger = &ledger_; break;
        case ResourceOwner::kRobot:
          ledger = ref.robot == id() ? &ledger_ : directory_.ledger_of_robot(ref.robot);
          if (ledger == nullptr) return Error(ErrorCode::kNotFound, inst->holder + " constrains unknown robot '" + ref.robot + "'");
          break;
        case ResourceOwner::kEnvironment:
          ledger = directory_.environment_ledger();
          if (ledger == nullptr) return Error(ErrorCode::kNotFound, inst->holder + " constrains the environment, which has no ledger");
          break;
      }
      auto kind = ledger->kind_of(ref.resource);
      if (kind && kind->name() != phi.kind()) {
        return Error(ErrorCode::kInvalidArgument, inst->holder + " constrains " + ref.describe() + " as " + phi.kind() +
                                                      " but it is of kind " + std::string(kind->name()));
      }
      out[ledger].push_back(Demand{inst->holder, ref.resource, std::move(phi), inst->action});
    }
  }
  return out;
}

Admission Robot::can_admit(std::string_view instance, Time t) {
  Admission a;
  Plan plan;
  Status s = build_plan(instance, plan, t);
  if (!s.ok()) {
    a.refusals.push_back(s.message());
    return a;
  }
  auto demands = demands_of(plan, t);
  if (!demands) {
    a.refusals.push_back(demands.error().message());
    return a;
  }
  for (const auto& [ledger, ds] : *demands) a.merge(ledger->check(ds, t));
  return a;
}

Result<Admission> Robot::admit(std::string_view instance, Time t) {
  Instance* root = find(instance);
  if (root == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  if (root->admitted()) {
    root->requested = true;
    return Admission{};
  }
  Plan plan;
  COMUTAR_RETURN_IF_ERROR(build_plan(instance, plan, t));
  auto demands = demands_of(plan, t);
  if (!demands) return demands.error();
  Admission a;
  for (const auto& [ledger, ds] : *demands) a.merge(ledger->check(ds, t));
  if (!a.admitted()) {
    std::string why;
    for (const auto& r : a.refusals) why += (why.empty() ? "" : "; ") + r;
    return Error(ErrorCode::kResourceExceeded, why);
  }
  std::vector<DemandTarget*> done;
  for (auto& [ledger, ds] : *demands) {
    Status s = ledger->reserve(ds, t);
    if (!s.ok()) {  // cannot happen single-threaded after check(); undo anyway
      for (DemandTarget* l : done) {
        for (Instance* inst : plan.order) l->release(inst->holder);
      }
      return s.error();
    }
    done.push_back(ledger);
    for (Instance* inst : plan.order) inst->reserved_on.insert(ledger);
  }
  for (Instance* inst : plan.order) {
    inst->state = ActionState::kAdmitted;
    inst->last_error.clear();
    inst->admitted_seq = ++admissions_;
  }
  for (auto& [consumer, producer] : plan.links) {
    consumer.first->inputs[consumer.second] = {producer.first->name, producer.second};
    producer.first->needed_by.insert(consumer.first->name);
  }
  root->requested = true;
  return a;
}

std::vector<Robot::Instance*> Robot::producers_first(const std::vector<Instance*>& roots) {
  std::vector<Instance*> order;
  std::set<Instance*> seen;
  std::function<void(Instance*)> visit = [&](Instance* inst) {
    if (!seen.insert(inst).second) return;
    for (auto& [port, src] : inst->inputs) {
      if (Instance* p = find(src.first)) visit(p);
    }
    order.push_back(inst);
  };
  for (Instance* root : roots) visit(root);
  return order;
}

std::vector<Robot::Instance*> Robot::activation_order() {
  std::vector<Instance*> admitted;
  for (auto& inst : instances_) {
    if (inst->admitted()) admitted.push_back(inst.get());
  }
  return producers_first(admitted);
}

Status Robot::activate(std::string_view instance, Time t) {
  now_ = t;
  Instance* root = find(instance);
  if (root == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  const bool was_admitted = root->admitted();
  if (!was_admitted) {
    auto a = admit(instance, t);
    if (!a) return a.error();
  }
  root->requested = true;
  // The chain under root, producers first.
  const std::vector<Instance*> chain = producers_first({root});
  std::vector<Instance*> started;
  for (Instance* inst : chain) {
    if (inst->state == ActionState::kActive) continue;
    Status s = guarded("activate", [&] { return inst->action->activate(*inst->ctx); });
    if (!s.ok()) {
      inst->last_error = s.message();
      for (auto it = started.rbegin(); it != started.rend(); ++it) {
        Instance* started_inst = *it;
        (void)guarded("deactivate", [&] {
          started_inst->action->deactivate(*started_inst->ctx);
          return Status();
        });
        started_inst->state = ActionState::kAdmitted;
      }
      if (!was_admitted) (void)release(instance, t);
      return Error(s.error().code(), inst->holder + ": " + s.message());
    }
    inst->state = ActionState::kActive;
    inst->active_since = t;
    started.push_back(inst);
  }
  return {};
}

void Robot::free_instance(Instance& inst, Time t) {
  if (inst.state == ActionState::kActive) {
    Status s = guarded("deactivate", [&] {
      inst.action->deactivate(*inst.ctx);
      return Status();
    });
    if (!s.ok()) spdlog::warn("[{}] {}", inst.holder, s.message());
  }
  for (DemandTarget* l : inst.reserved_on) l->release(inst.holder);
  inst.reserved_on.clear();
  if (inst.state != ActionState::kFailed) inst.state = ActionState::kIdle;
  inst.requested = false;
  auto inputs = std::move(inst.inputs);
  inst.inputs.clear();
  for (auto& [port, src] : inputs) {
    Instance* p = find(src.first);
    if (p == nullptr) continue;
    p->needed_by.erase(inst.name);
    if (!p->requested && p->needed_by.empty() && p->admitted()) free_instance(*p, t);
  }
}

Status Robot::configure_for_task(std::string_view instance, const TaskSpec& task) {
  Instance* inst = find(instance);
  if (inst == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  if (inst->admitted()) {
    return Error(ErrorCode::kFailedPrecondition, inst->holder + " is " + to_string(inst->state) + ": cannot take a task");
  }
  auto values = inst->base_params.values();
  for (const auto& [k, v] : task.params.values()) {
    const ParamSpec* spec = inst->manifest.find_param(k);
    if (spec == nullptr) continue;  // the task says more than this action needs
    ParamValue value = v;
    if (spec->type == ParamType::kDouble && std::holds_alternative<std::int64_t>(v)) {
      value = static_cast<double>(std::get<std::int64_t>(v));
    }
    Status ok = spec->check(value);
    if (!ok.ok()) return Error(ErrorCode::kInvalidArgument, "task " + task.id + ": parameter " + k + ": " + ok.message());
    values[k] = value;
  }
  auto created = catalog_->create(inst->manifest.name);
  if (!created) return created.error();
  std::shared_ptr<Action> action = std::move(*created);
  Parameters old_params = inst->params;
  std::shared_ptr<Action> old_action = inst->action;
  inst->params = Parameters(std::move(values));
  inst->action = action;
  Status configured = guarded("configure", [&] { return action->configure(*inst->ctx); });
  if (!configured.ok()) {
    inst->params = std::move(old_params);
    inst->action = std::move(old_action);
    return Error(configured.error().code(), "task " + task.id + ": " + inst->name + ": " + configured.message());
  }
  return {};
}

Result<double> Robot::cost_estimate(std::string_view instance, const TaskSpec& task) const {
  const Instance* inst = find(instance);
  if (inst == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  double cost = 0.0;
  Status s = guarded("cost_estimate", [&] {
    cost = inst->action->cost_estimate(task, *inst->ctx);
    return Status();
  });
  if (!s.ok()) return s.error();
  if (!std::isfinite(cost) || cost < 0) {
    return Error(ErrorCode::kPluginError, inst->holder + " bid a cost of " + std::to_string(cost) +
                                              " for task " + task.id + ": a cost must be finite and not negative");
  }
  return cost;
}

bool Robot::resolvable(const Instance& inst, std::set<std::string>& visiting) const {
  if (!visiting.insert(inst.name).second) return false;
  bool ok = true;
  for (const Port& in : inst.manifest.inputs) {
    if (inst.feeds.count(in.name) != 0) continue;
    const std::string type = resolved_type(inst.manifest, inst.params, in);
    bool found = false;
    for (const auto& other : instances_) {
      if (found) break;
      if (other.get() == &inst || !serves_locally(other->manifest, other->params, other->state)) continue;
      for (const Port& out : other->manifest.outputs) {
        if (resolved_type(other->manifest, other->params, out) != type) continue;
        std::set<std::string> v = visiting;
        found = resolvable(*other, v);
        break;
      }
    }
    ok = ok && found;
  }
  visiting.erase(inst.name);
  return ok;
}

std::vector<std::vector<Robot::MissingInput>> Robot::gap_options(const Instance& inst, std::set<std::string>& visiting) const {
  std::vector<std::vector<MissingInput>> options{{}};
  visiting.insert(inst.name);
  for (const Port& in : inst.manifest.inputs) {
    if (inst.feeds.count(in.name) != 0) continue;
    const std::string type = resolved_type(inst.manifest, inst.params, in);
    std::vector<std::vector<MissingInput>> mine;
    bool local = false;
    for (const auto& other : instances_) {
      if (local) break;
      if (other.get() == &inst || !serves_locally(other->manifest, other->params, other->state) ||
          visiting.count(other->name) != 0) {
        continue;
      }
      bool produces = false;
      for (const Port& out : other->manifest.outputs) produces = produces || resolved_type(other->manifest, other->params, out) == type;
      if (!produces) continue;
      std::set<std::string> v = visiting;
      if (resolvable(*other, v)) {
        local = true;
        break;
      }
      v = visiting;
      for (auto& option : gap_options(*other, v)) mine.push_back(std::move(option));
    }
    if (local) continue;
    std::string from;
    if (const ParamSpec* f = inst.manifest.find_param("from_action"); f != nullptr && f->type == ParamType::kString) {
      from = inst.params.text("from_action");
    }
    mine.push_back({MissingInput{inst.name, in.name, type, from}});  // or feed this input itself
    std::vector<std::vector<MissingInput>> combined;
    for (const auto& a : options) {
      for (const auto& b : mine) {
        if (combined.size() >= 16) break;  // enough alternatives to try
        auto both = a;
        both.insert(both.end(), b.begin(), b.end());
        combined.push_back(std::move(both));
      }
    }
    options = std::move(combined);
  }
  visiting.erase(inst.name);
  return options;
}

std::vector<std::vector<Robot::MissingInput>> Robot::missing_inputs(std::string_view instance) const {
  const Instance* inst = find(instance);
  if (inst == nullptr) return {};
  std::set<std::string> visiting;
  if (resolvable(*inst, visiting)) return {};
  visiting.clear();
  return gap_options(*inst, visiting);
}

std::string Robot::port_type(std::string_view instance, const Port& port) const {
  const Instance* inst = find(instance);
  return inst == nullptr ? port.type : resolved_type(inst->manifest, inst->params, port);
}

std::vector<std::string> Robot::chain_of(std::string_view instance) const {
  std::vector<std::string> out;
  const Instance* root = find(instance);
  if (root == nullptr) return out;
  std::function<void(const Instance*)> visit = [&](const Instance* inst) {
    if (std::find(out.begin(), out.end(), inst->name) != out.end()) return;
    for (const auto& [port, src] : inst->inputs) {
      if (const Instance* p = find(src.first)) visit(p);
    }
    out.push_back(inst->name);
  };
  visit(root);
  return out;
}

Status Robot::connect_feed(std::string_view instance, std::string_view port, std::shared_ptr<InputFeed> feed) {
  Instance* inst = find(instance);
  if (inst == nullptr) return Error(ErrorCode::kNotFound, id() + " has no action instance '" + std::string(instance) + "'");
  const bool declared = std::any_of(inst->manifest.inputs.begin(), inst->manifest.inputs.end(),
                                    [&](const Port& p) { return p.name == port; });
  if (!declared) {
    return Error(ErrorCode::kInvalidArgument, inst->name + " has no input port '" + std::string(port) + "'");
  }
  if (!feed) return Error(ErrorCode::kInvalidArgument, "no feed for " + inst->name + "/" + std::string(port));
  inst->feeds[std::string(port)] = std::move(feed);
  return {};
}

void Robot::disconnect_feed(std::string_view instance, std::string_view port) {
  if (Instance* inst = find(instance)) inst->feeds.erase(std::string(port));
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

Parameters Robot::remaining(std::string_view instance, const TaskSpec& task) const {
  const Instance* inst = find(instance);
  if (inst == nullptr) return task.params;
  std::map<std::string, ParamValue, std::less<>> out = task.params.values();
  (void)guarded("remaining", [&] {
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
    if (inst->state != ActionState::kActive) continue;
    Status s = guarded("step", [&] { return inst->action->step(*inst->ctx); });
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

void Robot::enable_motion(MotionSettings settings) {
  motion_ = std::move(settings);
  feasibility_ = std::make_unique<PositionFeasibility>(motion_.footprint_radius, motion_.safety_margin);
  feasibility_->set_obstacles(motion_.map);
}

void Robot::control(Time t) {
  MotionReport report;
  report.t = t;
  auto stop = [&](std::string why) {
    if (devices_.drive != nullptr) devices_.drive->command(0.0, 0.0);
    report.stopped_because = std::move(why);
    last_motion_ = report;
  };
  if (devices_.drive == nullptr) return stop("no drive");
  // The pose estimate: the newest robot-pose an active action produced.
  std::optional<RobotPose> pose;
  for (const auto& inst : instances_) {
    if (inst->state != ActionState::kActive) continue;
    for (const auto& [port, sample] : inst->outputs) {
      const RobotPose* p = sample.get<RobotPose>();
      if (p != nullptr && (!pose || p->stamp > pose->stamp)) pose = *p;
    }
  }
  if (!pose) return stop("no pose estimate");
  // Who is in the game: active actions. In a conflict only those constraining position can be
  // the cause, and among them the latest admitted lose first.
  std::vector<Instance*> players;
  for (auto& inst : instances_) {
    if (inst->state == ActionState::kActive) players.push_back(inst.get());
  }
  std::vector<Instance*> constraining;
  for (Instance* inst : players) {
    const bool holds_position = std::any_of(inst->manifest.constraints.begin(), inst->manifest.constraints.end(),
                                            [](const ConstraintDecl& d) {
                                              return d.owner == ResourceOwner::kSelf && d.kind == "position";
                                            });
    if (holds_position) constraining.push_back(inst);
  }
  // Who loses first: actions that do not ask for motion (stalling one of them still leaves the
  // robot a reason to move; stalling the one that drives it leaves the robot standing in the
  // same conflict for ever), then the latest admitted. Asked only when a conflict has to be
  // resolved, once per action and tick.
  std::map<Instance*, bool> drives;
  auto wants_motion = [&](Instance* inst) {
    auto it = drives.find(inst);
    if (it != drives.end()) return it->second;
    MotionCandidate here;
    here.path.push_back(pose->pose);
    std::optional<double> s;
    (void)guarded("score_motion", [&] {
      s = inst->action->score_motion(here, *inst->ctx);
      return Status();
    });
    return drives[inst] = s.has_value();
  };
  auto loses_first = [&](Instance* a, Instance* b) {
    const bool da = wants_motion(a);
    const bool db = wants_motion(b);
    if (da != db) return !da;
    return a->admitted_seq > b->admitted_seq;
  };
  std::set<std::string> excluded;  // holders
  std::set<std::string> stalled;   // instance names
  std::set<Instance*> refusers;    // refused a candidate in velocity space
  FeasibilityResult result;
  bool any_scored = false;
  for (std::size_t round = 0;; ++round) {
    auto region_value = ledger_.load("position", t, excluded);
    const Region region = region_value ? std::get<Region>(*region_value) : Region::everywhere();
    auto score = [&](const MotionCandidate& c) {
      double total = 0.0;
      for (Instance* inst : players) {
        if (stalled.count(inst->name) != 0) continue;
        std::optional<double> s;
        (void)guarded("score_motion", [&] {
          s = inst->action->score_motion(c, *inst->ctx);
          return Status();
        });
        if (s && std::isfinite(*s)) {
          total += *s;
          any_scored = true;
        }
      }
      return total;
    };
    auto admits = [&](const MotionCandidate& c) {
      for (Instance* inst : players) {
        if (stalled.count(inst->name) != 0) continue;
        bool ok = true;
        (void)guarded("admits_motion", [&] {
          ok = inst->action->admits_motion(c, *inst->ctx);
          return Status();
        });
        if (!ok) {
          refusers.insert(inst);
          return false;
        }
      }
      return true;
    };
    result = feasibility_->evaluate(pose->pose, last_motion_.v, last_motion_.w, motion_.limits, motion_.window, region,
                                    score, admits);
    // Actions that refused candidates constrain the motion too: they may lose a conflict.
    for (Instance* inst : refusers) {
      if (std::find(constraining.begin(), constraining.end(), inst) == constraining.end()) constraining.push_back(inst);
    }
    if (!result.conflict() || round >= constraining.size()) break;
    std::sort(constraining.begin() + static_cast<std::ptrdiff_t>(round), constraining.end(), loses_first);
    // A conflict: leave out the lowest-priority constraining action not yet left out, and retry.
    Instance* loser = constraining[round];
    stalled.insert(loser->name);
    excluded.insert(loser->holder);
  }
  report.sampled = result.sampled;
  report.outside = result.outside;
  report.blocked = result.blocked;
  report.refused = result.refused;
  report.admissible = result.admissible;
  report.stalled.assign(stalled.begin(), stalled.end());
  for (const std::string& name : stalled) {
    if (stalled_.count(name) == 0) stall_log_.emplace_back(t, name);
  }
  stalled_ = stalled;
  if (result.conflict()) return stop("no admissible motion");
  if (!any_scored) return stop("no active action asks for motion");
  report.v = result.best->v;
  report.w = result.best->w;
  devices_.drive->command(report.v, report.w);
  last_motion_ = report;
}

std::optional<std::string> Robot::fail_if_silent(std::string_view instance, Time t, double stale_after) {
  auto st = state(instance);
  if (!st || *st != ActionState::kActive || manifest_of(instance)->outputs.empty()) return std::nullopt;
  const double since = active_since(instance).value_or(t);
  const double last = std::max(since, last_output(instance).value_or(since));
  if (t - last <= stale_after) return std::nullopt;
  const std::string what = "nothing for " + format_fixed(t - last) + " s";
  (void)fail(instance, "produced " + what, t);
  return what;
}

}  // namespace comutar
