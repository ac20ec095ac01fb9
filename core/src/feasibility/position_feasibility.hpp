// Position feasibility (paper §III-A.3, Figs. 1-2): the position resource checked in velocity
// space. The dynamic window of (v, ω) reachable in one control period is sampled; each
// candidate's footprint is forward-simulated over a short horizon and checked with FCL against
// obstacles, against the region where every active action admits the robot (⊕ = ∩ of their
// constraints), and against the actions' admissible sets in velocity space. Among the admissible candidates the one that serves the actions best is chosen;
// none admissible is a conflict. FCL stays behind this interface (only this folder includes it).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "comutar/motion.hpp"
#include "comutar/resource.hpp"
#include "comutar/types.hpp"

namespace comutar {

struct ObstacleShape {
  enum class Kind { kCircle, kBox } kind = Kind::kCircle;
  double x = 0, y = 0;
  double radius = 0;                       // circle
  double length = 0, width = 0, theta = 0;  // box
};

struct KinematicLimits {
  double max_linear_velocity = 0.5, max_angular_velocity = 1.5;
  double max_linear_acceleration = 1.0, max_angular_acceleration = 3.0;
  bool allow_reverse = false;
};

struct DynamicWindowOptions {
  int linear_samples = 15;   // samples of v across the window
  int angular_samples = 15;  // samples of ω across the window
  double control_period = 0.1;  // s: the window is what the accelerations reach in this time
  int horizon_steps = 10;       // forward simulation steps
  double step = 0.1;            // s per step
};

struct FeasibilityResult {
  std::size_t sampled = 0;
  std::size_t outside = 0;     // leave the region the active actions admit (or, starting outside it, do not return)
  std::size_t blocked = 0;     // hit an obstacle within the horizon
  std::size_t refused = 0;     // outside an action's admissible set in velocity space
  std::size_t admissible = 0;  // inside the region and collision free all along
  std::optional<MotionCandidate> best;  // the admissible candidate with the highest score
  double best_score = 0.0;
  bool conflict() const { return !best.has_value(); }
};

// Higher is better; called only for admissible candidates.
using CandidateScore = std::function<double(const MotionCandidate&)>;
// The velocity-space constraints: false leaves a candidate out (called for collision-free ones
// inside the region).
using CandidateFilter = std::function<bool(const MotionCandidate&)>;

class PositionFeasibility {
 public:
  // Candidates are checked with the footprint inflated by `margin`, which covers the motion
  // between two checked poses of the horizon.
  explicit PositionFeasibility(double footprint_radius, double margin = 0.0);
  ~PositionFeasibility();
  PositionFeasibility(const PositionFeasibility&) = delete;
  PositionFeasibility& operator=(const PositionFeasibility&) = delete;

  // Replaces the obstacles (the world's and those detected); rebuilds the broad phase.
  void set_obstacles(const std::vector<ObstacleShape>& obstacles);
  std::size_t obstacle_count() const;

  bool collides(const Pose2D& pose) const;
  FeasibilityResult evaluate(const Pose2D& pose, double v, double w, const KinematicLimits& limits,
                             const DynamicWindowOptions& window, const Region& admissible,
                             const CandidateScore& score, const CandidateFilter& admits = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace comutar
