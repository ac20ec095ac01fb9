// survey (Table II, §IV-C): pass close to every point of a rectangular area at least once. It
// does not restrict position (Fig. 8): it scores motion by the new area a candidate would cover,
// and, where nothing new is in reach, by getting closer to the nearest uncovered cell. Its sensor
// may limit the speed of a pass (max_speed): a constraint in velocity space.
#include <algorithm>
#include <cmath>
#include <limits>

#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

class Survey final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "survey",
        .description = "covers a rectangular area: the robot passes within sensing range of every cell",
        .inputs = {{"pose", "robot-pose", "where the robot is"}},
        .outputs = {},
        .tasks = {"survey"},
        .params = {ParamSpec::number("x0", -3.0, -1e4, 1e4, "m", "area"), ParamSpec::number("x1", 3.0, -1e4, 1e4, "m", "area"),
                   ParamSpec::number("y0", -3.0, -1e4, 1e4, "m", "area"), ParamSpec::number("y1", 3.0, -1e4, 1e4, "m", "area"),
                   ParamSpec::number("cell", 0.5, 0.05, 100.0, "m", "grid resolution"),
                   ParamSpec::number("sensing_radius", 1.0, 0.05, 100.0, "m", "cells this close are covered"),
                   ParamSpec::number("weight", 1.0, 0.0, 1000.0, "", "weight of its motion score"),
                   ParamSpec::number("max_speed", 100.0, 0.01, 100.0, "m/s",
                                     "fastest pass its sensor allows (a velocity-space constraint); no limit by default"),
                   ParamSpec::text("covered", "",
                                   "cells already covered, one '0' or '1' per cell, row by row in x: a survey re-opened "
                                   "over what another robot left"),
                   ParamSpec::number("cpu", 0.1, 0.0, 8.0, "cores", "processing")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "processing"}},
    };
  }

  Status configure(ActionContext& ctx) override {
    const Parameters& p = ctx.params();
    x0_ = p.number("x0");
    y0_ = p.number("y0");
    cell_ = p.number("cell");
    const double w = p.number("x1") - x0_;
    const double h = p.number("y1") - y0_;
    if (!(w > 0) || !(h > 0)) return Error(ErrorCode::kInvalidArgument, "the survey area has zero or negative size");
    nx_ = std::max(1, static_cast<int>(std::ceil(w / cell_)));
    ny_ = std::max(1, static_cast<int>(std::ceil(h / cell_)));
    covered_.assign(static_cast<std::size_t>(nx_ * ny_), false);
    covered_count_ = 0;
    radius_ = p.number("sensing_radius");
    const std::string& done = p.text("covered");
    if (!done.empty()) {
      if (done.size() != covered_.size() || done.find_first_not_of("01") != std::string::npos) {
        return Error(ErrorCode::kInvalidArgument, "'covered' must hold one 0 or 1 for each of the " +
                                                      std::to_string(covered_.size()) + " cells");
      }
      for (std::size_t i = 0; i < covered_.size(); ++i) {
        covered_[i] = done[i] == '1';
        covered_count_ += covered_[i] ? 1 : 0;
      }
    }
    return {};
  }

  Status step(ActionContext& ctx) override {
    auto pose = ctx.input_as<RobotPose>("pose");
    if (!pose) return {};
    here_ = pose->pose;
    have_pose_ = true;
    for_cells_near(here_.x, here_.y, [&](std::size_t i) {
      if (!covered_[i]) {
        covered_[i] = true;
        ++covered_count_;
      }
    });
    nearest_now_ = nearest_uncovered(here_);  // the same for every candidate scored this tick
    return {};
  }

  std::optional<double> score_motion(const MotionCandidate& c, const ActionContext& ctx) const override {
    if (!have_pose_ || c.path.empty() || covered_count_ == covered_.size()) return std::nullopt;
    std::size_t fresh = 0;
    const Pose2D& end = c.path.back();
    for_cells_near(end.x, end.y, [&](std::size_t i) { fresh += covered_[i] ? 0 : 1; });
    // Nothing new in reach: head for the nearest uncovered cell (metres gained over the horizon).
    const double nearest_now = nearest_now_;
    const double nearest_then = nearest_uncovered(end);
    const double area = static_cast<double>(fresh) * cell_ * cell_;
    return ctx.params().number("weight") * (area + (nearest_now - nearest_then));
  }

  // Velocity space: no faster than its sensor allows while there is area left to cover.
  bool admits_motion(const MotionCandidate& c, const ActionContext& ctx) const override {
    return covered_count_ == covered_.size() || std::abs(c.v) <= ctx.params().number("max_speed") + 1e-9;
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", ctx.params().number("cpu"))};
  }

  // Metres of sweeping left, plus the drive to the nearest uncovered cell when the robot's pose
  // is known (its pose input, from a running localize).
  double cost_estimate(const TaskSpec& /*task*/, const ActionContext& ctx) const override {
    const double sweep = static_cast<double>(covered_.size() - covered_count_) * cell_;
    std::optional<Pose2D> at = have_pose_ ? std::optional<Pose2D>(here_) : std::nullopt;
    if (auto p = ctx.input_as<RobotPose>("pose")) at = p->pose;
    if (!at || covered_count_ == covered_.size()) return sweep;
    return sweep + nearest_uncovered(*at);
  }

  // Given up, what is left is the same area with the cells covered so far marked: the survey
  // re-opened over it starts from there, not from scratch.
  std::map<std::string, ParamValue, std::less<>> remaining(const TaskSpec& task) const override {
    auto out = task.params.values();
    std::string done(covered_.size(), '0');
    for (std::size_t i = 0; i < covered_.size(); ++i) done[i] = covered_[i] ? '1' : '0';
    out["covered"] = done;
    return out;
  }

  double progress() const override {
    return covered_.empty() ? 0.0 : static_cast<double>(covered_count_) / static_cast<double>(covered_.size());
  }

 private:
  // Distance from p to the centre of the nearest cell not covered yet (infinity when none is left).
  double nearest_uncovered(const Pose2D& p) const {
    double nearest = std::numeric_limits<double>::infinity();  // squared, until the end
    for (int ix = 0; ix < nx_; ++ix) {
      const double dx = p.x - (x0_ + (ix + 0.5) * cell_);
      for (int iy = 0; iy < ny_; ++iy) {
        if (covered_[index(ix, iy)]) continue;
        const double dy = p.y - (y0_ + (iy + 0.5) * cell_);
        nearest = std::min(nearest, dx * dx + dy * dy);
      }
    }
    return std::sqrt(nearest);
  }
  std::size_t index(int ix, int iy) const { return static_cast<std::size_t>(ix * ny_ + iy); }
  template <class Fn>
  void for_cells_near(double x, double y, Fn&& fn) const {
    const int ix0 = std::max(0, static_cast<int>(std::floor((x - radius_ - x0_) / cell_)));
    const int ix1 = std::min(nx_ - 1, static_cast<int>(std::floor((x + radius_ - x0_) / cell_)));
    const int iy0 = std::max(0, static_cast<int>(std::floor((y - radius_ - y0_) / cell_)));
    const int iy1 = std::min(ny_ - 1, static_cast<int>(std::floor((y + radius_ - y0_) / cell_)));
    for (int ix = ix0; ix <= ix1; ++ix) {
      for (int iy = iy0; iy <= iy1; ++iy) {
        const double cx = x0_ + (ix + 0.5) * cell_;
        const double cy = y0_ + (iy + 0.5) * cell_;
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= radius_ * radius_) fn(index(ix, iy));
      }
    }
  }

  double x0_ = 0, y0_ = 0, cell_ = 0.5, radius_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<bool> covered_;
  std::size_t covered_count_ = 0;
  double nearest_now_ = 0.0;
  Pose2D here_;
  bool have_pose_ = false;
};

}  // namespace

COMUTAR_PLUGIN("survey", registrar) { registrar.add_action<Survey>(); }
