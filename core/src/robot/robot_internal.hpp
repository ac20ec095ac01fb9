// Robot's private parts, shared by its source files (robot.cpp: composition and state;
// robot_admission.cpp: chains and Eq. 5; robot_motion.cpp: motion control). Not an API.
#pragma once

#include <algorithm>
#include <exception>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "model/format.hpp"
#include "robot/plugin_watch.hpp"
#include "robot/robot.hpp"

namespace comutar {

// Runs a plugin hook of `holder` ("<robot>/<instance>"); an exception it throws becomes a
// kPluginError naming the hook. The hook is marked in PluginWatch while it runs (a crash, exit()
// or overrun in it names it).
template <class Fn>
Status guarded(const std::string& holder, const char* hook, Fn&& fn) {
  // Only step() is timed by the watchdog. Compared by hand: a string_view's strlen on every hook
  // call (about 225 candidate motions scored per control tick) showed in profiles.
  const bool step = hook[0] == 's' && hook[1] == 't' && hook[2] == 'e' && hook[3] == 'p' && hook[4] == '\0';
  PluginWatch::Scope in_hook(holder, hook, step);
  try {
    return fn();
  } catch (const std::exception& e) {
    return Error(ErrorCode::kPluginError, std::string(hook) + " threw: " + e.what());
  } catch (...) {
    return Error(ErrorCode::kPluginError, std::string(hook) + " threw a non-standard exception");
  }
}

// A port of type * takes its instance's "type" parameter when the action declares one (the
// paper's export/import data: the same action for any information type).
inline std::string resolved_type(const ActionManifest& manifest, const Parameters& params, const Port& port) {
  if (port.type != kAnyType) return port.type;
  const ParamSpec* spec = manifest.find_param("type");
  if (spec == nullptr || spec->type != ParamType::kString || !params.has("type")) return port.type;
  return params.text("type");
}

// Can this instance produce for actions on its own robot? Not when it failed, nor when its
// action declares a flag "remote_only" that is set (export_data feeds teammates only).
inline bool serves_locally(const ActionManifest& manifest, const Parameters& params, ActionState state) {
  if (state == ActionState::kFailed) return false;
  const ParamSpec* spec = manifest.find_param("remote_only");
  return spec == nullptr || spec->type != ParamType::kBool || !params.flag("remote_only");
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
  bool held = false;                  // held still: not stepped, and the robot does not move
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

}  // namespace comutar
