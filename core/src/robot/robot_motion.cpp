#include "robot/robot_internal.hpp"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>

#include "model/format.hpp"

namespace comutar {

void Robot::control(Time t) {
  MotionReport report;
  report.t = t;
  auto stop = [&](std::string why) {
    if (devices_.drive != nullptr) devices_.drive->command(0.0, 0.0);
    report.stopped_because = std::move(why);
    last_motion_ = report;
  };
  if (devices_.drive == nullptr) return stop("no drive");
  // The pose estimate: the newest robot-pose an active action produced.
  std::optional<RobotPose> pose;
  for (const auto& inst : instances_) {
    if (inst->state != ActionState::kActive) continue;
    for (const auto& [port, sample] : inst->outputs) {
      const RobotPose* p = sample.get<RobotPose>();
      if (p != nullptr && (!pose || p->stamp > pose->stamp)) pose = *p;
    }
  }
  if (!pose) return stop("no pose estimate");
  // Who is in the game: active actions. In a conflict only those constraining position can be
  // the cause, and among them the latest admitted lose first.
  std::vector<Instance*> players;
  for (auto& inst : instances_) {
    if (inst->state == ActionState::kActive) players.push_back(inst.get());
  }
  std::vector<Instance*> constraining;
  for (Instance* inst : players) {
    const bool holds_position = std::any_of(inst->manifest.constraints.begin(), inst->manifest.constraints.end(),
                                            [](const ConstraintDecl& d) {
                                              return d.owner == ResourceOwner::kSelf && d.kind == "position";
                                            });
    if (holds_position) constraining.push_back(inst);
  }
  // Who loses first: actions that do not ask for motion (stalling one of them still leaves the
  // robot a reason to move; stalling the one that drives it leaves the robot standing in the
  // same conflict for ever), then the latest admitted. Asked only when a conflict has to be
  // resolved, once per action and tick.
  std::map<Instance*, bool> drives;
  auto wants_motion = [&](Instance* inst) {
    auto it = drives.find(inst);
    if (it != drives.end()) return it->second;
    MotionCandidate here;
    here.path.push_back(pose->pose);
    std::optional<double> s;
    (void)guarded("score_motion", [&] {
      s = inst->action->score_motion(here, *inst->ctx);
      return Status();
    });
    return drives[inst] = s.has_value();
  };
  auto loses_first = [&](Instance* a, Instance* b) {
    const bool da = wants_motion(a);
    const bool db = wants_motion(b);
    if (da != db) return !da;
    return a->admitted_seq > b->admitted_seq;
  };
  std::set<std::string> excluded;  // holders
  std::set<std::string> stalled;   // instance names
  std::set<Instance*> refusers;    // refused a candidate in velocity space
  FeasibilityResult result;
  bool any_scored = false;
  for (std::size_t round = 0;; ++round) {
    auto region_value = ledger_.load("position", t, excluded);
    const Region region = region_value ? std::get<Region>(*region_value) : Region::everywhere();
    auto score = [&](const MotionCandidate& c) {
      double total = 0.0;
      for (Instance* inst : players) {
        if (stalled.count(inst->name) != 0) continue;
        std::optional<double> s;
        (void)guarded("score_motion", [&] {
          s = inst->action->score_motion(c, *inst->ctx);
          return Status();
        });
        if (s && std::isfinite(*s)) {
          total += *s;
          any_scored = true;
        }
      }
      return total;
    };
    auto admits = [&](const MotionCandidate& c) {
      for (Instance* inst : players) {
        if (stalled.count(inst->name) != 0) continue;
        bool ok = true;
        (void)guarded("admits_motion", [&] {
          ok = inst->action->admits_motion(c, *inst->ctx);
          return Status();
        });
        if (!ok) {
          refusers.insert(inst);
          return false;
        }
      }
      return true;
    };
    result = feasibility_->evaluate(pose->pose, last_motion_.v, last_motion_.w, motion_.limits, motion_.window, region,
                                    score, admits);
    // Actions that refused candidates constrain the motion too: they may lose a conflict.
    for (Instance* inst : refusers) {
      if (std::find(constraining.begin(), constraining.end(), inst) == constraining.end()) constraining.push_back(inst);
    }
    if (!result.conflict() || round >= constraining.size()) break;
    std::sort(constraining.begin() + static_cast<std::ptrdiff_t>(round), constraining.end(), loses_first);
    // A conflict: leave out the lowest-priority constraining action not yet left out, and retry.
    Instance* loser = constraining[round];
    stalled.insert(loser->name);
    excluded.insert(loser->holder);
  }
  report.sampled = result.sampled;
  report.outside = result.outside;
  report.blocked = result.blocked;
  report.refused = result.refused;
  report.admissible = result.admissible;
  report.stalled.assign(stalled.begin(), stalled.end());
  for (const std::string& name : stalled) {
    if (stalled_.count(name) == 0) stall_log_.emplace_back(t, name);
  }
  stalled_ = stalled;
  if (result.conflict()) return stop("no admissible motion");
  if (!any_scored) return stop("no active action asks for motion");
  report.v = result.best->v;
  report.w = result.best->w;
  devices_.drive->command(report.v, report.w);
  last_motion_ = report;
}

std::optional<std::string> Robot::fail_if_silent(std::string_view instance, Time t, double stale_after) {
  auto st = state(instance);
  if (!st || *st != ActionState::kActive || manifest_of(instance)->outputs.empty()) return std::nullopt;
  const double since = active_since(instance).value_or(t);
  const double last = std::max(since, last_output(instance).value_or(since));
  if (t - last <= stale_after) return std::nullopt;
  const std::string what = "nothing for " + format_fixed(t - last) + " s";
  (void)fail(instance, "produced " + what, t);
  return what;
}

}  // namespace comutar
