// localize (Table II): produces robot-pose by composing the robot's start pose with odometry.
#include <cmath>

#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

class Localize final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "localize",
        .description = "publishes the robot's pose in the map frame from its start pose and odometry",
        .inputs = {},
        .outputs = {{"pose", "robot-pose", "pose in the map frame"}},
        .tasks = {},
        .params = {ParamSpec::number("rate_hz", 20.0, 0.1, 1000.0, "Hz", "publication rate"),
                   ParamSpec::number("start_x", 0.0, -1e6, 1e6, "m", "start pose in the map"),
                   ParamSpec::number("start_y", 0.0, -1e6, 1e6, "m", "start pose in the map"),
                   ParamSpec::number("start_theta", 0.0, -M_PI, M_PI, "rad", "start heading in the map"),
                   ParamSpec::number("position_stddev", 0.01, 0.0, 10.0, "m", "reported position uncertainty"),
                   ParamSpec::number("heading_stddev", 0.01, 0.0, M_PI, "rad", "reported heading uncertainty"),
                   ParamSpec::number("cpu", 0.02, 0.0, 8.0, "cores", "processing"),
                   ParamSpec::integer("pose_bytes", 136, 1, 65536, "bytes per pose sample on the wire")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "processing"},
                        {ResourceOwner::kSelf, "bandwidth", "bandwidth", "rate × pose size"}},
    };
  }

  Status configure(ActionContext& ctx) override {
    const Parameters& p = ctx.params();
    period_ = 1.0 / p.number("rate_hz");
    start_ = {p.number("start_x"), p.number("start_y"), p.number("start_theta")};
    return {};
  }

  Status activate(ActionContext& ctx) override {
    if (ctx.devices().odometry == nullptr) {
      return Error(ErrorCode::kFailedPrecondition, "robot " + ctx.robot_id() + " has no odometry");
    }
    next_ = ctx.now();
    return {};
  }

  Status step(ActionContext& ctx) override {
    if (ctx.now() + 1e-9 < next_) return {};
    next_ += period_;
    if (next_ < ctx.now()) next_ = ctx.now() + period_;
    auto odom = ctx.devices().odometry->pose(ctx.now());
    if (!odom) return {};
    const Parameters& p = ctx.params();
    RobotPose out;
    out.stamp = ctx.now();
    out.frame_id = "map";
    out.robot_id = ctx.robot_id();
    out.pose = compose(start_, odom->pose);
    const double sp = p.number("position_stddev");
    const double sh = p.number("heading_stddev");
    out.covariance = {sp * sp, 0, 0, 0, sp * sp, 0, 0, 0, sh * sh};
    return ctx.output_as("pose", std::move(out));
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    const double mbps = p.number("rate_hz") * static_cast<double>(p.integer("pose_bytes")) * 8.0 / 1e6;
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", p.number("cpu")),
            ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", mbps)};
  }

 private:
  double period_ = 0.05;
  double next_ = 0.0;
  Pose2D start_;
};

}  // namespace

COMUTAR_PLUGIN("localize", registrar) { registrar.add_action<Localize>(); }
