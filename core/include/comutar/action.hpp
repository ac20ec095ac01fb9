// Actions (paper §III-A, Def. 1): modules that produce data, consume data or accomplish a task.
// An action declares everything about itself once, in code, in a static manifest(); the runtime
// validates a robot's composition against it before anything runs.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "comutar/constraint.hpp"
#include "comutar/devices.hpp"
#include "comutar/information_type.hpp"
#include "comutar/motion.hpp"
#include "comutar/result.hpp"

namespace comutar {

struct Port {
  std::string name{};  // unique among the action's inputs (or outputs)
  std::string type{};  // an information type name, or kAnyType
  std::string description{};
};

enum class ParamType { kBool, kInt, kDouble, kString };
const char* to_string(ParamType type) noexcept;

using ParamValue = std::variant<bool, std::int64_t, double, std::string>;
std::string describe(const ParamValue& value);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  ParamValue default_value = 0.0;
  std::optional<double> min;  // inclusive bounds, for kInt and kDouble
  std::optional<double> max;
  std::string unit;
  std::string description;

  static ParamSpec number(std::string name, double def, std::optional<double> min, std::optional<double> max,
                          std::string unit, std::string description);
  static ParamSpec integer(std::string name, std::int64_t def, std::optional<double> min,
                           std::optional<double> max, std::string description);
  static ParamSpec flag(std::string name, bool def, std::string description);
  static ParamSpec text(std::string name, std::string def, std::string description);

  // Does `value` have this parameter's type and lie in its range? The error says why not.
  Status check(const ParamValue& value) const;
};

// Declares which resource an action constrains; the function itself comes from the instance.
struct ConstraintDecl {
  ResourceOwner owner = ResourceOwner::kSelf;
  std::string resource{};  // resource name on the owner
  std::string kind{};      // resource kind name
  std::string description{};
};

struct ActionManifest {
  std::string name{};  // the action type, e.g. "read_laser"; unique within a runtime
  std::string description{};
  std::vector<Port> inputs{};
  std::vector<Port> outputs{};
  std::vector<std::string> tasks{};  // task kinds this action can accomplish
  std::vector<ParamSpec> params{};
  std::vector<ConstraintDecl> constraints{};

  const ParamSpec* find_param(std::string_view param) const;
  // Internal consistency: unique port and parameter names, defaults within their own ranges.
  Status check() const;
};

// The values of an action instance's parameters: the manifest's defaults overridden by the
// robot manifest. Typed getters throw std::logic_error on a name the action did not declare.
class Parameters {
 public:
  Parameters() = default;
  explicit Parameters(std::map<std::string, ParamValue, std::less<>> values) : values_(std::move(values)) {}
  bool has(std::string_view name) const { return values_.find(name) != values_.end(); }
  double number(std::string_view name) const;  // kDouble or kInt
  std::int64_t integer(std::string_view name) const;
  bool flag(std::string_view name) const;
  const std::string& text(std::string_view name) const;
  const std::map<std::string, ParamValue, std::less<>>& values() const { return values_; }

 private:
  const ParamValue& at(std::string_view name) const;
  std::map<std::string, ParamValue, std::less<>> values_;
};

// What the current state of one of the robot's own resources looks like to an action.
struct ResourceUsage {
  std::string resource;
  std::string kind;
  ResourceValue capacity;
  ResourceValue load;  // ⊕ of every reserved demand at the time asked
};

// A task offered to an action (the auction's announcement, trimmed to what bidding needs).
struct TaskSpec {
  std::string id;
  std::string kind;
  Parameters params;
};

enum class LogLevel { kDebug, kInfo, kWarn, kError };

// What the runtime gives an action in each hook.
class ActionContext {
 public:
  virtual ~ActionContext() = default;
  virtual Time now() const = 0;
  virtual const std::string& robot_id() const = 0;
  virtual const std::string& instance_name() const = 0;
  virtual const Parameters& params() const = 0;
  // Latest sample connected to an input port; nullopt when nothing has arrived yet.
  virtual std::optional<Sample> input(std::string_view port) const = 0;
  // Publish a sample on an output port; an error when the port or the type is wrong.
  virtual Status output(std::string_view port, Sample sample) = 0;
  virtual std::vector<ResourceUsage> resources() const = 0;
  virtual Devices& devices() = 0;
  virtual void log(LogLevel level, std::string_view message) = 0;

  template <class T>
  std::optional<T> input_as(std::string_view port) const {
    auto s = input(port);
    if (!s) return std::nullopt;
    const T* p = s->template get<T>();
    if (p == nullptr) return std::nullopt;
    return *p;
  }
  template <class T>
  Status output_as(std::string_view port, T value) {
    const double stamp = now();
    return output(port, Sample::of(std::move(value), stamp));
  }
};

class Action {
 public:
  virtual ~Action() = default;
  // Lifecycle, in this order: configure once, then activate / step* / deactivate, repeatable.
  virtual Status configure(ActionContext& /*ctx*/) { return {}; }
  virtual Status activate(ActionContext& /*ctx*/) { return {}; }
  virtual Status step(ActionContext& ctx) = 0;
  virtual void deactivate(ActionContext& /*ctx*/) {}
  // The constraint functions φ(t) of this instance (after configure); one per ConstraintDecl.
  virtual std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const = 0;
  // Expected cost of accomplishing `task`, used for bidding; lower is better.
  virtual double cost_estimate(const TaskSpec& /*task*/, const ActionContext& /*ctx*/) const { return 1.0; }
  // Progress toward the task this action accomplishes, in [0, 1]; never decreases (paper §III-E).
  virtual double progress() const { return 0.0; }
  // What is left of `task` when this action gives it up, as the parameters of the task to
  // re-auction (a survey: the area not covered yet); by default the task as it was.
  virtual std::map<std::string, ParamValue, std::less<>> remaining(const TaskSpec& task) const {
    return task.params.values();
  }
  // How well a motion candidate serves this action, higher is better; nullopt when the action
  // does not care how the robot moves. Called every control tick for admissible candidates only.
  virtual std::optional<double> score_motion(const MotionCandidate& /*candidate*/, const ActionContext& /*ctx*/) const {
    return std::nullopt;
  }
  // A constraint in velocity space (paper §III-A.3): may the robot move as `candidate` says
  // while this action runs? The runtime keeps only candidates that every active action admits,
  // inside the ∩ of the position constraints and clear of obstacles; an empty intersection is a
  // conflict, resolved by stalling the lowest-priority action that constrains the motion.
  virtual bool admits_motion(const MotionCandidate& /*candidate*/, const ActionContext& /*ctx*/) const { return true; }
};

}  // namespace comutar
