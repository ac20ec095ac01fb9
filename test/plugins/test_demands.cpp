// Test plugin: actions whose constraint functions are set by parameters, so tests can script
// any load on any resource (including absurd values the ledger must refuse), plus actions
// that misbehave in each hook.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include <sys/syscall.h>
#include <unistd.h>

#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

struct NoOp : Action {
  Status step(ActionContext&) override { return {}; }
};

class BandwidthDemand final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "bandwidth_demand",
            .description = "a fixed bandwidth demand on its own robot (any value, for tests)",
            .params = {ParamSpec::number("mbps", 0.0, -1e9, 1e9, "Mb/s", "demand"),
                       ParamSpec::flag("nan", false, "demand NaN instead")},
            .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "mbps"}}};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const double v = ctx.params().flag("nan") ? std::nan("") : ctx.params().number("mbps");
    return {ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", v)};
  }
};

class RampDemand final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "ramp_demand",
            .description = "bandwidth demand growing with time: slope * t",
            .params = {ParamSpec::number("slope", 1.0, 0.0, 1e6, "Mb/s/s", "growth")},
            .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "slope * t"}}};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const double slope = ctx.params().number("slope");
    return {ConstraintFunction(ResourceRef::self("bandwidth"), "bandwidth", [slope](Time t) { return slope * t; })};
  }
};

class RemoteBandwidthDemand final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "remote_bandwidth_demand",
            .description = "relays through another robot: its bandwidth and its position (Fig. 5)",
            .params = {ParamSpec::text("gateway", "", "robot that relays"),
                       ParamSpec::number("mbps", 0.0, 0.0, 1e6, "Mb/s", "relayed stream"),
                       ParamSpec::number("x0", -1.0, -1e6, 1e6, "m", "where the gateway must stay"),
                       ParamSpec::number("x1", 1.0, -1e6, 1e6, "m", ""),
                       ParamSpec::number("y0", -1.0, -1e6, 1e6, "m", ""),
                       ParamSpec::number("y1", 1.0, -1e6, 1e6, "m", "")},
            .constraints = {{ResourceOwner::kRobot, "bandwidth", "bandwidth", "relayed stream"},
                            {ResourceOwner::kRobot, "position", "position", "keep the link up"}}};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    const std::string gw = p.text("gateway");
    return {ConstraintFunction::constant(ResourceRef::on_robot(gw, "bandwidth"), "bandwidth", p.number("mbps")),
            ConstraintFunction::constant(ResourceRef::on_robot(gw, "position"), "position",
                                         Region::box(p.number("x0"), p.number("x1"), p.number("y0"), p.number("y1")))};
  }
};

class EnvironmentDemand final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "environment_demand",
            .description = "a share of an environment resource (l = 0)",
            .params = {ParamSpec::number("mbps", 0.0, 0.0, 1e6, "Mb/s", "share of the shared spectrum")},
            .constraints = {{ResourceOwner::kEnvironment, "spectrum", "bandwidth", "shared radio spectrum"}}};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::environment("spectrum"), "bandwidth", ctx.params().number("mbps"))};
  }
};

class RegionDemand final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "region_demand",
            .description = "the robot must stay in a box",
            .params = {ParamSpec::number("x0", 0.0, -1e6, 1e6, "m", ""), ParamSpec::number("x1", 1.0, -1e6, 1e6, "m", ""),
                       ParamSpec::number("y0", 0.0, -1e6, 1e6, "m", ""), ParamSpec::number("y1", 1.0, -1e6, 1e6, "m", "")},
            .constraints = {{ResourceOwner::kSelf, "position", "position", "stay in the box"}}};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    return {ConstraintFunction::constant(ResourceRef::self("position"), "position",
                                         Region::box(p.number("x0"), p.number("x1"), p.number("y0"), p.number("y1")))};
  }
};

class ThrowsInStep final : public Action {
 public:
  static ActionManifest manifest() {
    return {.name = "throws_in_step",
            .description = "throws from step() after a number of good steps",
            .params = {ParamSpec::integer("good_steps", 0, 0, 1000000, "steps before it throws"),
                       ParamSpec::number("mbps", 1.0, 0.0, 1e6, "Mb/s", "demand while admitted")},
            .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "mbps"}}};
  }
  Status step(ActionContext& ctx) override {
    if (steps_++ >= ctx.params().integer("good_steps")) throw std::runtime_error("boom in step");
    return {};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", ctx.params().number("mbps"))};
  }

 private:
  std::int64_t steps_ = 0;
};

class ThrowsInConstructor final : public NoOp {
 public:
  ThrowsInConstructor() { throw std::runtime_error("boom in constructor"); }
  static ActionManifest manifest() { return {.name = "throws_in_constructor", .description = "cannot be built"}; }
  std::vector<ConstraintFunction> constraints(const ActionContext&) const override { return {}; }
};

class ThrowsInConfigure final : public NoOp {
 public:
  static ActionManifest manifest() { return {.name = "throws_in_configure", .description = "fails to configure"}; }
  Status configure(ActionContext&) override { throw std::runtime_error("boom in configure"); }
  std::vector<ConstraintFunction> constraints(const ActionContext&) const override { return {}; }
};

class FailsActivate final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "fails_activate",
            .description = "refuses to activate",
            .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "1 Mb/s"}}};
  }
  Status activate(ActionContext&) override { return Error(ErrorCode::kFailedPrecondition, "device missing"); }
  std::vector<ConstraintFunction> constraints(const ActionContext&) const override {
    return {ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", 1.0)};
  }
};

class UndeclaredConstraint final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "undeclared_constraint", .description = "returns a constraint it never declared"};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext&) const override {
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", 0.1)};
  }
};

// Declares cpu, bandwidth and position, returns only the first two: a forgotten constraint.
class ForgetsConstraint final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "forgets_constraint",
            .description = "declares a position constraint and never returns it",
            .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "processing"},
                            {ResourceOwner::kSelf, "bandwidth", "bandwidth", "a stream"},
                            {ResourceOwner::kSelf, "position", "position", "where it works"}}};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext&) const override {
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", 0.1),
            ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", 1.0)};
  }
};

// Consumes robot-pose, produces nothing: the end of a chain for tests of input connection.
class PoseConsumer final : public Action {
 public:
  static ActionManifest manifest() {
    return {.name = "pose_consumer",
            .description = "records the poses it receives",
            .inputs = {{"pose", "robot-pose", ""}},
            .tasks = {"follow-pose"}};
  }
  Status step(ActionContext& ctx) override {
    if (auto p = ctx.input_as<RobotPose>("pose")) last_x_ = p->pose.x;
    return {};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext&) const override { return {}; }
  double progress() const override { return last_x_ > 0 ? 1.0 : 0.0; }

 private:
  double last_x_ = 0.0;
};

// A task action with a scripted bid: its cost (or NaN, infinity) and a bandwidth demand, so that
// auctions can be run on known costs and capacities.
class PricedTask final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "priced_task",
            .description = "accomplishes 'priced' tasks at a cost given by its parameters",
            .tasks = {"priced"},
            .params = {ParamSpec::number("cost", 1.0, -1e9, 1e9, "", "its bid"),
                       ParamSpec::text("bid", "number", "number, nan or infinity"),
                       ParamSpec::number("mbps", 10.0, 0.0, 1e6, "Mb/s", "bandwidth while it runs"),
                       ParamSpec::flag("throws", false, "cost_estimate throws")},
            .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "mbps"}}};
  }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", ctx.params().number("mbps"))};
  }
  double cost_estimate(const TaskSpec& /*task*/, const ActionContext& ctx) const override {
    if (ctx.params().flag("throws")) throw std::runtime_error("no idea what it costs");
    const std::string& mode = ctx.params().text("bid");
    if (mode == "nan") return std::nan("");
    if (mode == "infinity") return HUGE_VAL;
    return ctx.params().number("cost");
  }
};

// A task done in `ticks` control ticks, for the task service's tests and benchmarks: many
// tasks complete quickly, each holding a little bandwidth while it runs.
class QuickTask final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "quick_task",
            .description = "accomplishes 'quick' tasks in a few ticks",
            .tasks = {"quick"},
            .params = {ParamSpec::integer("ticks", 3, 1, 100000, "control ticks to finish"),
                       ParamSpec::number("mbps", 1.0, 0.0, 1e6, "Mb/s", "bandwidth while it runs"),
                       ParamSpec::text("label", "", "carried, not read")},
            .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "mbps"}}};
  }
  Status activate(ActionContext& ctx) override {
    done_ = 0;
    ticks_ = ctx.params().integer("ticks");
    return {};
  }
  Status step(ActionContext&) override {
    if (done_ < ticks_) ++done_;
    return {};
  }
  double progress() const override { return ticks_ > 0 ? static_cast<double>(done_) / static_cast<double>(ticks_) : 0.0; }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", ctx.params().number("mbps"))};
  }

 private:
  std::int64_t done_ = 0, ticks_ = 1;
};

// A 'quick' task whose step() faults after `after_ticks` ticks, as a buggy plugin does: a
// segmentation fault, exit(0), _exit(0), quick_exit(0), the exit_group system call, abort() or a step() that never
// returns (#17 item 4's tests). It
// bids `cost`, low by default, so it wins over quick_task.
class FaultyTask final : public NoOp {
 public:
  static ActionManifest manifest() {
    return {.name = "faulty_task",
            .description = "accomplishes 'quick' tasks until its step() faults",
            .tasks = {"quick"},
            .params = {ParamSpec::text("fault", "segv", "segv, exit, _exit, quick_exit, exit_group, abort or hang"),
                       ParamSpec::integer("after_ticks", 5, 0, 1000000, "good ticks before the fault"),
                       ParamSpec::integer("ticks", 1000, 1, 1000000, "control ticks to finish"),
                       ParamSpec::number("cost", 0.1, 0.0, 1e9, "", "its bid"),
                       ParamSpec::number("mbps", 1.0, 0.0, 1e6, "Mb/s", "bandwidth while it runs"),
                       ParamSpec::text("label", "", "carried, not read")},
            .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "mbps"}}};
  }
  Status activate(ActionContext& ctx) override {
    done_ = 0;
    ticks_ = ctx.params().integer("ticks");
    return {};
  }
  Status step(ActionContext& ctx) override {
    if (done_ < ticks_) ++done_;
    if (done_ <= ctx.params().integer("after_ticks")) return {};
    const std::string& fault = ctx.params().text("fault");
    if (fault == "exit") std::exit(0);
    if (fault == "_exit") ::_exit(0);
    if (fault == "quick_exit") std::quick_exit(0);
    if (fault == "exit_group") ::syscall(SYS_exit_group, 0);
    if (fault == "abort") std::abort();
    if (fault == "hang") {
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    volatile int* nowhere = nullptr;
    *nowhere = 1;  // segv
    return {};
  }
  double progress() const override { return static_cast<double>(done_) / static_cast<double>(ticks_); }
  double cost_estimate(const TaskSpec&, const ActionContext& ctx) const override { return ctx.params().number("cost"); }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", ctx.params().number("mbps"))};
  }

 private:
  std::int64_t done_ = 0, ticks_ = 1000;
};

}  // namespace

COMUTAR_PLUGIN("test_demands", r) {
  r.add_action<QuickTask>();
  r.add_action<FaultyTask>();
  r.add_action<PricedTask>();
  r.add_action<BandwidthDemand>();
  r.add_action<RampDemand>();
  r.add_action<RemoteBandwidthDemand>();
  r.add_action<EnvironmentDemand>();
  r.add_action<RegionDemand>();
  r.add_action<ThrowsInStep>();
  r.add_action<ThrowsInConstructor>();
  r.add_action<ThrowsInConfigure>();
  r.add_action<FailsActivate>();
  r.add_action<UndeclaredConstraint>();
  r.add_action<ForgetsConstraint>();
  r.add_action<PoseConsumer>();
}
