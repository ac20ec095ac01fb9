// push_box (Table II, §IV-B): pushes a box to a goal pose, one pusher among several at its own
// place (`offset`) along the face. It first drives to that place behind the face, then pushes:
// each pusher's forward speed is the shared push speed minus the turn the box needs times its
// offset, so that pushers at different offsets turn the box together without talking to each
// other (they all see the same box). The box is steered back onto the line through the goal
// pose and turned to the goal's heading.
//
// It constrains motion in velocity space (paper §III-A.3): while pushing, only forward
// candidates no faster than `max_push_speed` with a bounded turn rate are admissible (a pusher
// must not back off the face or spin on it); it scores candidates by how close they come to the
// command its control law asks for. Progress: the fraction of the box's initial distance to the
// goal it has covered. Box and robot poses must be in the same frame.
#include <algorithm>
#include <cmath>
#include <optional>

#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

class PushBox final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "push_box",
        .description = "pushes a box to a goal pose, at its own place along the box's face",
        .inputs = {{"box", "box-pose", "the box"}, {"pose", "robot-pose", "where the robot is"}},
        .outputs = {},
        .tasks = {"push-box"},
        .params = {ParamSpec::number("goal_x", 3.0, -1e4, 1e4, "m", "the box's goal pose"),
                   ParamSpec::number("goal_y", 0.0, -1e4, 1e4, "m", "the box's goal pose"),
                   ParamSpec::number("goal_theta", 0.0, -M_PI, M_PI, "rad", "the box's goal heading"),
                   ParamSpec::number("offset", 0.0, -100.0, 100.0, "m",
                                     "this pusher's place along the face, left of the box's x axis positive"),
                   ParamSpec::number("robot_radius", 0.2, 0.01, 10.0, "m", "the pusher's footprint"),
                   ParamSpec::number("push_speed", 0.15, 0.01, 5.0, "m/s", "forward speed while pushing"),
                   ParamSpec::number("max_push_speed", 0.25, 0.01, 5.0, "m/s", "fastest admissible push"),
                   ParamSpec::number("max_push_turn", 0.6, 0.01, 10.0, "rad/s", "fastest admissible turn while pushing"),
                   ParamSpec::number("position_tolerance", 0.03, 0.001, 10.0, "m", "goal reached within"),
                   ParamSpec::number("angle_tolerance", 0.03, 0.001, 3.0, "rad", "goal heading reached within"),
                   ParamSpec::number("box_timeout", 1.0, 0.05, 100.0, "s", "an older box pose stops the push"),
                   ParamSpec::number("cpu", 0.05, 0.0, 8.0, "cores", "processing")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "processing"}},
    };
  }

  Status configure(ActionContext& ctx) override {
    const Parameters& p = ctx.params();
    if (p.number("push_speed") > p.number("max_push_speed")) {
      return Error(ErrorCode::kInvalidArgument, "push_speed exceeds max_push_speed");
    }
    goal_ = {p.number("goal_x"), p.number("goal_y"), p.number("goal_theta")};
    return {};
  }

  Status activate(ActionContext& /*ctx*/) override {
    phase_ = done_ ? Phase::kDone : Phase::kApproach;
    return {};
  }

  Status step(ActionContext& ctx) override {
    const Parameters& p = ctx.params();
    auto pose = ctx.input_as<RobotPose>("pose");
    auto box = ctx.input_as<BoxPose>("box");
    if (pose) {
      here_ = pose->pose;
      have_pose_ = true;
    }
    fresh_ = box && ctx.now() - box->stamp <= p.number("box_timeout");
    if (!fresh_ || !have_pose_) return {};
    box_ = *box;
    const double distance = std::hypot(goal_.x - box_.pose.x, goal_.y - box_.pose.y);
    if (!initial_distance_) initial_distance_ = std::max(distance, 1e-6);
    progress_ = std::max(progress_, std::clamp(1.0 - distance / *initial_distance_, 0.0, 1.0));
    const double along = (goal_.x - box_.pose.x) * std::cos(goal_.theta) + (goal_.y - box_.pose.y) * std::sin(goal_.theta);
    const double turn = wrap(goal_.theta - box_.pose.theta);
    if ((distance <= p.number("position_tolerance") && std::abs(turn) <= p.number("angle_tolerance")) ||
        (along <= 0 && phase_ == Phase::kPush)) {
      done_ = true;
      progress_ = 1.0;
      phase_ = Phase::kDone;
      return {};
    }
    // Where this pusher belongs: behind the face at its offset, facing along the box.
    // In the box's frame: how far behind its spot the robot is, and how far to the side. A
    // unicycle cannot step sideways, so it starts pushing once at the face, roughly in place,
    // and slides to its place along the face while pushing.
    const Pose2D spot = place(p);
    const double c = std::cos(box_.pose.theta), s = std::sin(box_.pose.theta);
    const double behind = (spot.x - here_.x) * c + (spot.y - here_.y) * s;
    const double aside = std::abs(-(spot.x - here_.x) * s + (spot.y - here_.y) * c);
    const double on_face = std::abs(-(here_.x - box_.pose.x) * s + (here_.y - box_.pose.y) * c);  // from the face's middle
    const double misaligned = std::abs(wrap(box_.pose.theta - here_.theta));
    if (phase_ == Phase::kApproach && std::abs(behind) < 0.08 && (aside < 0.2 || on_face < 0.5 * box_.width - 0.05) &&
        misaligned < 0.25) {
      phase_ = Phase::kPush;
    } else if (phase_ == Phase::kPush && (behind > 0.3 || on_face > 0.5 * box_.width + 0.1)) {
      phase_ = Phase::kApproach;  // lost the face: go back to its place
    }
    if (phase_ == Phase::kPush) command_ = push_command(p, along);
    return {};
  }

  std::optional<double> score_motion(const MotionCandidate& c, const ActionContext& ctx) const override {
    if (!have_pose_ || c.path.empty() || phase_ == Phase::kDone) return std::nullopt;
    if (!fresh_) return -4.0 * std::abs(c.v) - std::abs(c.w);  // no box in sight: stand still
    if (phase_ == Phase::kPush) return -4.0 * std::abs(c.v - command_.v) - std::abs(c.w - command_.w);
    // Approach: metres gained toward the spot, and the heading at the end of the horizon.
    const Pose2D spot = place(ctx.params());
    const Pose2D& end = c.path.back();
    const double now = std::hypot(here_.x - spot.x, here_.y - spot.y);
    const double then = std::hypot(end.x - spot.x, end.y - spot.y);
    const double heading = std::abs(wrap(box_.pose.theta - end.theta));
    return (now - then) - 0.3 * heading * std::exp(-then / 0.3) - (then < 0.1 ? 0.5 * std::abs(c.v) : 0.0);
  }

  bool admits_motion(const MotionCandidate& c, const ActionContext& ctx) const override {
    if (phase_ != Phase::kPush || !fresh_) return true;
    const Parameters& p = ctx.params();
    return c.v >= 0.0 && c.v <= p.number("max_push_speed") && std::abs(c.w) <= p.number("max_push_turn");
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", ctx.params().number("cpu"))};
  }

  // Drive to this pusher's place behind the face, then push the box the rest of the way. The
  // place, not the box's centre: of two pushers, each is cheaper on its own side, so an auction
  // does not send them across each other's path.
  // The chain's inputs as they are now (a bidding instance has not stepped yet).
  double cost_estimate(const TaskSpec& /*task*/, const ActionContext& ctx) const override {
    const auto pose = ctx.input_as<RobotPose>("pose");
    const auto box = ctx.input_as<BoxPose>("box");
    if (!pose || !box || ctx.now() - box->stamp > ctx.params().number("box_timeout")) return 10.0;
    const Pose2D spot = place(ctx.params(), *box);
    return std::hypot(pose->pose.x - spot.x, pose->pose.y - spot.y) +
           std::hypot(goal_.x - box->pose.x, goal_.y - box->pose.y);
  }

  double progress() const override { return progress_; }

 private:
  enum class Phase { kApproach, kPush, kDone };
  struct Command {
    double v = 0, w = 0;
  };

  Pose2D place(const Parameters& p) const { return place(p, box_); }
  static Pose2D place(const Parameters& p, const BoxPose& box) {
    const double c = std::cos(box.pose.theta), s = std::sin(box.pose.theta);
    const double back = 0.5 * box.length + p.number("robot_radius") + 0.01;
    const double off = p.number("offset");
    return {box.pose.x - back * c - off * s, box.pose.y - back * s + off * c, box.pose.theta};
  }

  Command push_command(const Parameters& p, double along) const {
    // Steer the box back onto the goal's line, and to its heading as it gets there.
    const double lateral =
        -(box_.pose.x - goal_.x) * std::sin(goal_.theta) + (box_.pose.y - goal_.y) * std::cos(goal_.theta);
    // The last half metre is for the heading: the line's pull fades out.
    const double pull = std::clamp(along / 0.5, 0.0, 1.0);
    const double wanted = goal_.theta - pull * std::atan(std::clamp(1.5 * lateral, -0.3, 0.3));
    const double box_turn = std::clamp(1.2 * wrap(wanted - box_.pose.theta), -0.3, 0.3);
    const double v0 = std::clamp(0.6 * along, 0.04, p.number("push_speed"));
    const double offset = p.number("offset");
    Command cmd;
    // Pushers at +offset speed up to turn the box clockwise: v = v0 − ω_box · offset.
    cmd.v = std::clamp(v0 - box_turn * offset, 0.0, p.number("max_push_speed"));
    // Keep facing along the box and at our place along the face.
    const double c = std::cos(box_.pose.theta), s = std::sin(box_.pose.theta);
    // A lone pusher turns the box by where it pushes: to its right of centre to turn it left.
    const double slide = offset - 0.5 * box_turn - (-(here_.x - box_.pose.x) * s + (here_.y - box_.pose.y) * c);
    cmd.w = std::clamp(1.5 * wrap(box_.pose.theta - here_.theta) + 0.8 * slide, -p.number("max_push_turn"),
                       p.number("max_push_turn"));
    return cmd;
  }

  Pose2D goal_;
  Pose2D here_;
  bool have_pose_ = false;
  bool fresh_ = false;
  BoxPose box_;
  Phase phase_ = Phase::kApproach;
  Command command_;
  std::optional<double> initial_distance_;
  double progress_ = 0.0;
  bool done_ = false;
};

}  // namespace

COMUTAR_PLUGIN("push_box", registrar) { registrar.add_action<PushBox>(); }
