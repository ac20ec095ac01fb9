// transport (Table II, §IV-C): visit a producer and a consumer waypoint in turn, `trips` times.
// It scores motion by how much closer a candidate brings the robot to the current waypoint, and
// constrains position to a corridor around the segment between the waypoints (the axis-aligned
// box that contains it), which is how far a multitasking robot may drift off the line (Fig. 7b).
#include <algorithm>
#include <cmath>

#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

class Transport final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "transport",
        .description = "shuttles between a producer and a consumer waypoint",
        .inputs = {{"pose", "robot-pose", "where the robot is"}},
        .outputs = {},
        .tasks = {"transport"},
        .params = {ParamSpec::number("producer_x", -5.0, -1e4, 1e4, "m", "producer waypoint"),
                   ParamSpec::number("producer_y", 0.0, -1e4, 1e4, "m", "producer waypoint"),
                   ParamSpec::number("consumer_x", 5.0, -1e4, 1e4, "m", "consumer waypoint"),
                   ParamSpec::number("consumer_y", 0.0, -1e4, 1e4, "m", "consumer waypoint"),
                   ParamSpec::integer("trips", 3, 1, 1000000, "producer -> consumer trips that complete the task"),
                   ParamSpec::number("tolerance", 0.3, 0.01, 10.0, "m", "how close counts as a visit"),
                   ParamSpec::number("corridor", 3.0, 0.1, 1e4, "m", "how far off the segment the robot may go"),
                   ParamSpec::number("weight", 1.0, 0.0, 1000.0, "", "weight of its motion score"),
                   ParamSpec::number("cpu", 0.05, 0.0, 8.0, "cores", "processing")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "processing"},
                        {ResourceOwner::kSelf, "position", "position", "corridor around the waypoints' segment"}},
    };
  }

  Status configure(ActionContext& ctx) override {
    const Parameters& p = ctx.params();
    waypoints_[0] = {p.number("producer_x"), p.number("producer_y"), 0};
    waypoints_[1] = {p.number("consumer_x"), p.number("consumer_y"), 0};
    if (std::hypot(waypoints_[1].x - waypoints_[0].x, waypoints_[1].y - waypoints_[0].y) <= p.number("tolerance")) {
      return Error(ErrorCode::kInvalidArgument, "producer and consumer waypoints are closer than the tolerance");
    }
    trips_wanted_ = p.integer("trips");
    return {};
  }

  Status step(ActionContext& ctx) override {
    auto pose = ctx.input_as<RobotPose>("pose");
    if (!pose) return {};
    here_ = pose->pose;
    const Pose2D& goal = waypoints_[target_];
    if (!have_pose_) leg_start_ = std::hypot(here_.x - goal.x, here_.y - goal.y);  // the way to the first waypoint
    have_pose_ = true;
    if (std::hypot(here_.x - goal.x, here_.y - goal.y) <= ctx.params().number("tolerance")) {
      if (target_ == 1) ++trips_done_;
      target_ = 1 - target_;
      leg_start_ = std::hypot(waypoints_[1].x - waypoints_[0].x, waypoints_[1].y - waypoints_[0].y);
    }
    return {};
  }

  std::optional<double> score_motion(const MotionCandidate& c, const ActionContext& ctx) const override {
    if (!have_pose_ || c.path.empty() || done()) return std::nullopt;
    const Pose2D& goal = waypoints_[target_];
    const double now = std::hypot(here_.x - goal.x, here_.y - goal.y);
    const double then = std::hypot(c.path.back().x - goal.x, c.path.back().y - goal.y);
    return ctx.params().number("weight") * (now - then);  // metres gained over the horizon
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    const double c = p.number("corridor");
    const Region corridor =
        Region::box(std::min(waypoints_[0].x, waypoints_[1].x) - c, std::max(waypoints_[0].x, waypoints_[1].x) + c,
                    std::min(waypoints_[0].y, waypoints_[1].y) - c, std::max(waypoints_[0].y, waypoints_[1].y) + c);
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", p.number("cpu")),
            ConstraintFunction::constant(ResourceRef::self("position"), "position", corridor)};
  }

  double cost_estimate(const TaskSpec& /*task*/, const ActionContext& ctx) const override {
    // Distance still to drive: to the current waypoint, then the remaining legs. Where the
    // robot is: its pose input (a running localize) when there is one yet.
    const double leg = std::hypot(waypoints_[1].x - waypoints_[0].x, waypoints_[1].y - waypoints_[0].y);
    std::optional<Pose2D> at = have_pose_ ? std::optional<Pose2D>(here_) : std::nullopt;
    if (auto p = ctx.input_as<RobotPose>("pose")) at = p->pose;
    const double to_goal = at ? std::hypot(at->x - waypoints_[target_].x, at->y - waypoints_[target_].y) : leg;
    return to_goal + leg * static_cast<double>(2 * std::max<std::int64_t>(0, trips_wanted_ - trips_done_) - 1);
  }

  // Given up (or its robot leaving), what is left is the trips not done yet.
  std::map<std::string, ParamValue, std::less<>> remaining(const TaskSpec& task) const override {
    auto out = task.params.values();
    out["trips"] = std::max<std::int64_t>(1, trips_wanted_ - trips_done_);
    return out;
  }

  // Trips done, with the trip in progress counted by distance: the leg to the producer is its
  // first half, the leg to the consumer its second. Never decreases.
  double progress() const override {
    if (trips_wanted_ <= 0) return 0.0;
    double partial = target_ == 1 ? 0.5 : 0.0;
    if (have_pose_ && !done() && leg_start_ > 0) {
      const Pose2D& to = waypoints_[target_];
      partial += 0.5 * std::clamp(1.0 - std::hypot(here_.x - to.x, here_.y - to.y) / leg_start_, 0.0, 1.0);
    }
    best_ = std::max(best_, std::min(1.0, (static_cast<double>(trips_done_) + partial) / static_cast<double>(trips_wanted_)));
    return done() ? 1.0 : best_;
  }

 private:
  bool done() const { return trips_done_ >= trips_wanted_; }
  Pose2D waypoints_[2];
  int target_ = 0;  // 0: producer, 1: consumer
  std::int64_t trips_done_ = 0;
  std::int64_t trips_wanted_ = 1;
  Pose2D here_;
  bool have_pose_ = false;
  mutable double best_ = 0.0;  // progress() is const and must not decrease
  double leg_start_ = 0.0;     // how far the current waypoint was when the leg began
};

}  // namespace

COMUTAR_PLUGIN("transport", registrar) { registrar.add_action<Transport>(); }
