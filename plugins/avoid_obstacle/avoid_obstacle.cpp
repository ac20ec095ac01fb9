// avoid_obstacle (Table II): accomplishes "avoid-obstacles" by constraining the position
// resource: the robot must keep its footprint, plus a margin, out of every recent obstacle.
// The constraint follows the latest obstacles, so φ_pos(t) changes as they arrive and expire.
#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

class AvoidObstacle final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "avoid_obstacle",
        .description = "keeps the robot out of the way of detected obstacles",
        .inputs = {{"obstacles", "obstacles", "obstacles to keep away from"}},
        .outputs = {},
        .tasks = {"avoid-obstacles"},
        .params = {ParamSpec::number("robot_radius", 0.2, 0.0, 10.0, "m", "radius of the robot's footprint"),
                   ParamSpec::number("safety_margin", 0.3, 0.0, 10.0, "m", "extra clearance"),
                   ParamSpec::number("memory", 1.0, 0.0, 60.0, "s", "how long an obstacle is remembered"),
                   ParamSpec::number("cpu", 0.05, 0.0, 8.0, "cores", "processing")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "processing"},
                        {ResourceOwner::kSelf, "position", "position", "keep-out discs around obstacles"}},
    };
  }

  Status step(ActionContext& ctx) override {
    if (auto obstacles = ctx.input_as<Obstacles>("obstacles")) latest_ = std::move(*obstacles);
    ++steps_;
    return {};
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    const double inflate = p.number("robot_radius") + p.number("safety_margin");
    const double memory = p.number("memory");
    auto phi = [this, inflate, memory](Time t) -> ResourceValue {
      Region r = Region::everywhere();
      if (latest_.stamp > 0.0 && t - latest_.stamp <= memory) {
        for (const Circle& c : latest_.obstacles) r.keep_out({c.x, c.y, c.radius + inflate});
      }
      return r;
    };
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", p.number("cpu")),
            ConstraintFunction(ResourceRef::self("position"), "position", phi)};
  }

  double cost_estimate(const TaskSpec& /*task*/, const ActionContext& ctx) const override {
    return ctx.params().number("cpu");
  }

  // A continuous task: it is never complete, so its progress is how long it has run, saturating.
  double progress() const override { return steps_ == 0 ? 0.0 : 1.0; }

 private:
  Obstacles latest_;
  long steps_ = 0;
};

}  // namespace

COMUTAR_PLUGIN("avoid_obstacle", registrar) { registrar.add_action<AvoidObstacle>(); }
