#include "robot/robot_internal.hpp"
#include "model/names.hpp"

#include <algorithm>
#include <functional>

#include <spdlog/spdlog.h>

#include "model/format.hpp"

namespace comutar {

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

// Every constraint the manifest declares must come back from constraints(): a declared demand
// that is silently absent is a plugin bug that admission would otherwise never see.
Status Robot::check_declared_returned(const Instance& inst, const std::vector<ConstraintFunction>& phis) const {
  std::vector<std::string> missing, returned;
  for (const ConstraintFunction& phi : phis) returned.push_back(phi.target().resource);
  for (const ConstraintDecl& d : inst.manifest.constraints) {
    const bool back = std::any_of(phis.begin(), phis.end(), [&](const ConstraintFunction& phi) {
      return phi.target().owner == d.owner && phi.target().resource == d.resource && phi.kind() == d.kind;
    });
    if (!back) missing.push_back(d.resource);
  }
  if (missing.empty()) return {};
  return Error(ErrorCode::kPluginError, inst.holder + " declared a constraint on " + join_names(missing) +
                                            " that constraints() did not return (returned: " + join_names(returned) +
                                            "); return every declared constraint, a zero demand if it does not apply");
}

Result<std::map<DemandTarget*, std::vector<Demand>>> Robot::demands_of(const Plan& plan, Time t) {
  now_ = t;
  std::map<DemandTarget*, std::vector<Demand>> out;
  for (Instance* inst : plan.order) {
    std::vector<ConstraintFunction> phis;
    Status got = guarded(inst->holder, "constraints", [&] {
      phis = inst->action->constraints(*inst->ctx);
      return Status();
    });
    if (!got.ok()) return Error(got.error().code(), inst->holder + ": " + got.message());
    COMUTAR_RETURN_IF_ERROR(check_declared_returned(*inst, phis));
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
  COMUTAR_ASSIGN_OR_RETURN(auto demands, demands_of(plan, t));
  Admission a;
  for (const auto& [ledger, ds] : demands) a.merge(ledger->check(ds, t));
  if (!a.admitted()) {
    std::string why;
    for (const auto& r : a.refusals) why += (why.empty() ? "" : "; ") + r;
    return Error(ErrorCode::kResourceExceeded, why);
  }
  std::vector<DemandTarget*> done;
  for (auto& [ledger, ds] : demands) {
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
    COMUTAR_ASSIGN_OR_RETURN(auto a, admit(instance, t));
  }
  root->requested = true;
  // The chain under root, producers first.
  const std::vector<Instance*> chain = producers_first({root});
  std::vector<Instance*> started;
  for (Instance* inst : chain) {
    if (inst->state == ActionState::kActive) continue;
    Status s = guarded(inst->holder, "activate", [&] { return inst->action->activate(*inst->ctx); });
    if (!s.ok()) {
      inst->last_error = s.message();
      for (auto it = started.rbegin(); it != started.rend(); ++it) {
        Instance* started_inst = *it;
        (void)guarded(started_inst->holder, "deactivate", [&] {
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
    Status s = guarded(inst.holder, "deactivate", [&] {
      inst.action->deactivate(*inst.ctx);
      return Status();
    });
    if (!s.ok()) spdlog::warn("[{}] {}", inst.holder, s.message());
  }
  for (DemandTarget* l : inst.reserved_on) l->release(inst.holder);
  inst.reserved_on.clear();
  if (inst.state != ActionState::kFailed) inst.state = ActionState::kIdle;
  inst.requested = false;
  inst.held = false;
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
  COMUTAR_ASSIGN_OR_RETURN(std::shared_ptr<Action> action, catalog_->create(inst->manifest.name));
  Parameters old_params = inst->params;
  std::shared_ptr<Action> old_action = inst->action;
  inst->params = Parameters(std::move(values));
  inst->action = action;
  Status configured = guarded(inst->holder, "configure", [&] { return action->configure(*inst->ctx); });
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
  Status s = guarded(inst->holder, "cost_estimate", [&] {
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

void Robot::preview_chain(std::string_view instance, Time t) {
  Instance* root = find(instance);
  if (root == nullptr || !root->admitted()) return;
  now_ = t;
  for (Instance* inst : producers_first({root})) {
    if (inst == root || inst->state != ActionState::kAdmitted) continue;
    Status ran = guarded(inst->holder, "activate", [&] { return inst->action->activate(*inst->ctx); });
    if (!ran.ok()) {
      spdlog::debug("[{}] not previewed for an estimate: {}", inst->holder, ran.message());
      continue;
    }
    ran = guarded(inst->holder, "step", [&] { return inst->action->step(*inst->ctx); });
    if (!ran.ok()) spdlog::debug("[{}] previewed step failed: {}", inst->holder, ran.message());
    (void)guarded(inst->holder, "deactivate", [&] {
      inst->action->deactivate(*inst->ctx);
      return Status();
    });
  }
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

std::vector<Robot::InputLink> Robot::input_links(std::string_view instance) const {
  std::vector<InputLink> out;
  const Instance* inst = find(instance);
  if (inst == nullptr) return out;
  for (const auto& [port, feed] : inst->feeds) {
    if (feed) out.push_back({port, feed->describe()});
  }
  for (const auto& [port, src] : inst->inputs) {
    if (inst->feeds.count(port) == 0) out.push_back({port, id() + "/" + src.first + "/" + src.second});
  }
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

}  // namespace comutar
