#include "robot/robot_internal.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <spdlog/spdlog.h>

#include "model/format.hpp"

namespace comutar {

// Who is in the game in one control tick: the active actions. In a conflict only those that
// constrain the position (or refused a candidate in velocity space) can be the cause; who loses
// first is an action that does not ask for motion (stalling one of them still leaves the robot a
// reason to move; stalling the one that drives it leaves the robot standing in the same conflict
// for ever), then the latest admitted. Lives for one tick, on the control thread.
class Robot::MotionArbiter {
 public:
  MotionArbiter(Robot& robot, const RobotPose& pose) : robot_(robot), pose_(pose) {
    for (auto& inst : robot_.instances_) {
      if (inst->state == ActionState::kActive) players_.push_back(inst.get());
    }
    for (Instance* inst : players_) {
      const bool holds_position = std::any_of(inst->manifest.constraints.begin(), inst->manifest.constraints.end(),
                                              [](const ConstraintDecl& d) {
                                                return d.owner == ResourceOwner::kSelf && d.kind == "position";
                                              });
      if (holds_position) constraining_.push_back(inst);
    }
  }

  // Evaluates the dynamic window, leaving out one more constraining action per conflict, until a
  // candidate exists or no action is left to leave out.
  FeasibilityResult resolve(Time t) {
    FeasibilityResult result;
    for (std::size_t round = 0;; ++round) {
      auto region_value = robot_.ledger_.load("position", t, excluded_);
      const Region region = region_value ? std::get<Region>(*region_value) : Region::everywhere();
      result = robot_.feasibility_->evaluate(
          pose_.pose, robot_.last_motion_.v, robot_.last_motion_.w, robot_.motion_.limits, robot_.motion_.window, region,
          [this](const MotionCandidate& c) { return score(c); }, [this](const MotionCandidate& c) { return admits(c); });
      // Actions that refused candidates constrain the motion too: they may lose a conflict.
      for (Instance* inst : refusers_) {
        if (std::find(constraining_.begin(), constraining_.end(), inst) == constraining_.end()) constraining_.push_back(inst);
      }
      if (!result.conflict() || round >= constraining_.size()) break;
      std::sort(constraining_.begin() + static_cast<std::ptrdiff_t>(round), constraining_.end(),
                [this](Instance* a, Instance* b) { return loses_first(a, b); });
      Instance* loser = constraining_[round];
      stalled_.insert(loser->name);
      excluded_.insert(loser->holder);
    }
    return result;
  }

  const std::set<std::string>& stalled() const { return stalled_; }
  bool any_scored() const { return any_scored_; }

 private:
  double score(const MotionCandidate& c) {
    double total = 0.0;
    for (Instance* inst : players_) {
      if (stalled_.count(inst->name) != 0) continue;
      std::optional<double> s;
      (void)guarded(inst->holder, "score_motion", [&] {
        s = inst->action->score_motion(c, *inst->ctx);
        return Status();
      });
      if (s && std::isfinite(*s)) {
        total += *s;
        any_scored_ = true;
      }
    }
    return total;
  }

  bool admits(const MotionCandidate& c) {
    for (Instance* inst : players_) {
      if (stalled_.count(inst->name) != 0) continue;
      bool ok = true;
      (void)guarded(inst->holder, "admits_motion", [&] {
        ok = inst->action->admits_motion(c, *inst->ctx);
        return Status();
      });
      if (!ok) {
        refusers_.insert(inst);
        return false;
      }
    }
    return true;
  }

  // Asked only when a conflict has to be resolved, once per action and tick.
  bool wants_motion(Instance* inst) {
    auto it = drives_.find(inst);
    if (it != drives_.end()) return it->second;
    MotionCandidate here;
    here.path.push_back(pose_.pose);
    std::optional<double> s;
    (void)guarded(inst->holder, "score_motion", [&] {
      s = inst->action->score_motion(here, *inst->ctx);
      return Status();
    });
    return drives_[inst] = s.has_value();
  }

  bool loses_first(Instance* a, Instance* b) {
    const bool da = wants_motion(a);
    const bool db = wants_motion(b);
    if (da != db) return !da;
    return a->admitted_seq > b->admitted_seq;
  }

  Robot& robot_;
  const RobotPose& pose_;
  std::vector<Instance*> players_;
  std::vector<Instance*> constraining_;
  std::map<Instance*, bool> drives_;
  std::set<std::string> excluded_;  // holders
  std::set<std::string> stalled_;   // instance names
  std::set<Instance*> refusers_;    // refused a candidate in velocity space
  bool any_scored_ = false;
};

bool Robot::any_active_needs_pose() const {
  MotionCandidate here;
  here.path.push_back(Pose2D{});
  for (const auto& inst : instances_) {
    if (inst->state != ActionState::kActive) continue;
    for (const Port& in : inst->manifest.inputs) {
      if (resolved_type(inst->manifest, inst->params, in) == "robot-pose") return true;
    }
    std::optional<double> s;
    (void)guarded(inst->holder, "score_motion", [&] {
      s = inst->action->score_motion(here, *inst->ctx);
      return Status();
    });
    if (s) return true;
  }
  return false;
}

std::optional<RobotPose> Robot::pose_estimate() const {
  std::optional<RobotPose> pose;
  for (const auto& inst : instances_) {
    if (inst->state != ActionState::kActive) continue;
    for (const auto& [port, sample] : inst->outputs) {
      const RobotPose* p = sample.get<RobotPose>();
      if (p != nullptr && (!pose || p->stamp > pose->stamp)) pose = *p;
    }
  }
  return pose;
}

void Robot::control(Time t) {
  MotionReport report;
  report.t = t;
  auto stop = [&](std::string why) {
    if (devices_.drive != nullptr) devices_.drive->command(0.0, 0.0);
    report.stopped_because = std::move(why);
    last_motion_ = report;
  };
  if (devices_.drive == nullptr) return stop("no drive");
  if (holds_still()) return stop("held still: a task it runs has lost its supervisor's acknowledgement");
  const std::optional<RobotPose> pose = pose_estimate();
  // Without a pose nothing can be checked; that only matters when an active action needs the
  // pose or asks to move (after a task, its chain's localize is released with it).
  if (!pose) return stop(any_active_needs_pose() ? "no pose estimate" : "no active action asks for motion");
  MotionArbiter arbiter(*this, *pose);
  const FeasibilityResult result = arbiter.resolve(t);
  report.sampled = result.sampled;
  report.outside = result.outside;
  report.blocked = result.blocked;
  report.refused = result.refused;
  report.admissible = result.admissible;
  const std::set<std::string>& stalled = arbiter.stalled();
  report.stalled.assign(stalled.begin(), stalled.end());
  for (const std::string& name : stalled) {
    if (stalled_.count(name) == 0) stall_log_.emplace_back(t, name);
  }
  stalled_ = stalled;
  if (result.conflict()) {
    track_stillness(report, true, pose->pose);
    return stop("no admissible motion");
  }
  report.v = result.best->v;
  report.w = result.best->w;
  track_stillness(report, arbiter.any_scored(), pose->pose);
  if (!arbiter.any_scored()) return stop("no active action asks for motion");
  devices_.drive->command(report.v, report.w);
  last_motion_ = report;
}

namespace {

// Why a robot asked to move stays put, from its dynamic window.
std::string stillness_reason(const MotionReport& r) {
  const std::string window = std::to_string(r.blocked) + " of " + std::to_string(r.sampled) +
                             " candidates blocked by obstacles, " + std::to_string(r.outside) + " outside its region, " +
                             std::to_string(r.refused) + " refused";
  if (r.admissible == 0) return "no admissible motion (" + window + ")";
  return "admissible motions exist but none gets it anywhere (" + window +
         "; is a goal outside the ∩ of its position constraints?)";
}

}  // namespace

// A robot that an action asks to move and that stays within 0.1 m of where it was (standing, or
// turning on the spot) for report_still_after says so, once per episode, and its motion report
// carries it (and so its progress reports). Covering 0.1 m takes less than report_still_after to
// count as moving: a robot that creeps there more slowly (jitter of a drive commanded across
// processes) stays still, from a new anchor. The reason is put in words only from then on: this
// runs every control tick.
void Robot::track_stillness(MotionReport& report, bool asks, const Pose2D& at) {
  const bool away = still_since_ && std::hypot(at.x - still_at_.x, at.y - still_at_.y) > 0.1;
  const bool creeping = away && report.t - still_anchored_ >= motion_.report_still_after;
  if (creeping) {
    still_at_ = at;
    still_anchored_ = report.t;
  }
  if (!asks || (away && !creeping)) {
    if (still_reported_) spdlog::info("[{}] moves again at t={}", id(), format_fixed(report.t));
    still_since_.reset();
    still_reported_ = false;
    if (!asks) return;
  }
  if (!still_since_) {
    still_since_ = report.t;
    still_at_ = at;
    still_anchored_ = report.t;
  }
  report.still_for = report.t - *still_since_;
  if (report.still_for + 1e-9 < motion_.report_still_after) return;
  report.still_because = stillness_reason(report);
  if (!still_reported_) {
    still_reported_ = true;
    spdlog::warn("[{}] has not moved for {} s although an action asks it to: {}", id(), format_fixed(report.still_for),
                 report.still_because);
  }
}

std::optional<std::string> Robot::fail_if_silent(std::string_view instance, Time t, double stale_after,
                                                 double first_output) {
  auto st = state(instance);
  if (!st || *st != ActionState::kActive || manifest_of(instance)->outputs.empty()) return std::nullopt;
  const double since = active_since(instance).value_or(t);
  const std::optional<Time> output = last_output(instance);
  const bool produced = output && *output >= since;
  const double last = produced ? *output : since;
  if (t - last <= (produced ? stale_after : std::max(stale_after, first_output))) return std::nullopt;
  const std::string what = "nothing for " + format_fixed(t - last) + " s";
  (void)fail(instance, "produced " + what, t);
  return what;
}

}  // namespace comutar
