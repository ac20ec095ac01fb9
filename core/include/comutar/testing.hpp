// Testing an action without a robot: a context that records what the action does, devices a
// test scripts, and parameters built as the runtime builds them (namespace comutar::testkit, as
// `testing` is GoogleTest's). Header-only and part of the
// installed SDK, so that a plugin's tests build out of tree with nothing but find_package(comutar)
// (docs/examples/scan_stats/scan_stats_test.cpp). A test drives the hooks itself, in the
// runtime's order: configure, then activate / step* / deactivate.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "comutar/action.hpp"
#include "comutar/devices.hpp"

namespace comutar::testkit {

// The parameters the runtime would give an instance: the manifest's defaults overridden by
// `values` (an int where a number is declared is widened), each checked against its spec. An
// undeclared name is an error, as in a robot manifest.
inline Result<Parameters> parameters(const ActionManifest& manifest,
                                     const std::map<std::string, ParamValue, std::less<>>& values = {}) {
  std::map<std::string, ParamValue, std::less<>> out;
  for (const ParamSpec& p : manifest.params) out[p.name] = p.default_value;
  for (const auto& [name, value] : values) {
    const ParamSpec* spec = manifest.find_param(name);
    if (spec == nullptr) {
      return Error(ErrorCode::kInvalidArgument, manifest.name + " has no parameter '" + name + "'");
    }
    ParamValue v = value;
    if (spec->type == ParamType::kDouble && std::holds_alternative<std::int64_t>(v)) {
      v = static_cast<double>(std::get<std::int64_t>(v));
    }
    if (Status ok = spec->check(v); !ok.ok()) return Error(ok.error().code(), name + ": " + ok.message());
    out[name] = std::move(v);
  }
  return Parameters(std::move(out));
}

// A range sensor that returns the scan the test sets in `next` (stamped with the time asked),
// or nothing once `halted`; `reads` counts the calls.
class ScriptedRangeSensor final : public RangeSensor {
 public:
  std::optional<RangeData> scan(Time t) override {
    ++reads;
    if (halted) return std::nullopt;
    RangeData s = next;
    s.stamp = t;
    return s;
  }
  RangeData next;
  bool halted = false;
  int reads = 0;
};

// Odometry at the pose the test sets in `current` (the odometry frame), or nothing once `halted`.
class ScriptedOdometry final : public OdometrySource {
 public:
  std::optional<RobotPose> pose(Time t) override {
    if (halted) return std::nullopt;
    RobotPose p;
    p.stamp = t;
    p.frame_id = "odom";
    p.pose = current;
    return p;
  }
  Pose2D current;
  bool halted = false;
};

// A drive that remembers every command.
class RecordingDrive final : public VelocityActuator {
 public:
  void command(double linear, double angular) override { commands.emplace_back(linear, angular); }
  std::vector<std::pair<double, double>> commands;
};

// The context the runtime gives an action, run by the test: it sets the time, the inputs, the
// resources' state and the devices, and reads back every output and log line. Outputs are
// checked as the runtime checks them (a declared port, its declared type).
class FakeContext final : public ActionContext {
 public:
  FakeContext(ActionManifest manifest, Parameters params, std::string robot = "r1", std::string instance = "")
      : manifest_(std::move(manifest)),
        params_(std::move(params)),
        robot_(std::move(robot)),
        instance_(instance.empty() ? manifest_.name : std::move(instance)) {}

  // What the test controls.
  Time t = 0.0;
  Devices device_set;  // point its members at Scripted* devices (or leave null: no such device)
  std::vector<ResourceUsage> usage;
  void set_input(const std::string& port, Sample sample) { inputs_[port] = std::move(sample); }
  template <class T>
  void set_input_as(const std::string& port, T value) {
    set_input(port, Sample::of(std::move(value), t));
  }
  void clear_input(const std::string& port) { inputs_.erase(port); }

  // What the action did.
  const std::vector<Sample>& outputs(const std::string& port) const {
    static const std::vector<Sample> none;
    auto it = outputs_.find(port);
    return it == outputs_.end() ? none : it->second;
  }
  template <class T>
  std::optional<T> last_output_as(const std::string& port) const {
    const auto& all = outputs(port);
    if (all.empty() || all.back().get<T>() == nullptr) return std::nullopt;
    return *all.back().get<T>();
  }
  std::vector<std::pair<LogLevel, std::string>> logs;

  // ActionContext.
  Time now() const override { return t; }
  const std::string& robot_id() const override { return robot_; }
  const std::string& instance_name() const override { return instance_; }
  const Parameters& params() const override { return params_; }
  std::optional<Sample> input(std::string_view port) const override {
    auto it = inputs_.find(std::string(port));
    if (it == inputs_.end()) return std::nullopt;
    return it->second;
  }
  Status output(std::string_view port, Sample sample) override {
    for (const Port& p : manifest_.outputs) {
      if (p.name != port) continue;
      if (p.type != kAnyType && p.type != sample.type()) {
        return Error(ErrorCode::kInvalidArgument,
                     instance_ + ": output '" + p.name + "' carries " + p.type + ", not " + sample.type());
      }
      outputs_[p.name].push_back(std::move(sample));
      return {};
    }
    return Error(ErrorCode::kInvalidArgument, instance_ + " has no output port '" + std::string(port) + "'");
  }
  std::vector<ResourceUsage> resources() const override { return usage; }
  Devices& devices() override { return device_set; }
  void log(LogLevel level, std::string_view message) override { logs.emplace_back(level, std::string(message)); }

 private:
  ActionManifest manifest_;
  Parameters params_;
  std::string robot_, instance_;
  std::map<std::string, Sample, std::less<>> inputs_;
  std::map<std::string, std::vector<Sample>, std::less<>> outputs_;
};

}  // namespace comutar::testkit
