// Motion in velocity space (paper §III-A.3, Fig. 1): a candidate command and the path the
// robot's footprint would follow under it. Actions that care how the robot moves score
// candidates; the runtime picks, among those inside every active action's position
// constraint and free of obstacles, the one that serves all of them best.
#pragma once

#include <vector>

#include "comutar/types.hpp"

namespace comutar {

struct MotionCandidate {
  double v = 0.0;  // m/s
  double w = 0.0;  // rad/s
  std::vector<Pose2D> path;  // poses over the horizon, in the frame of the robot's pose estimate
};

}  // namespace comutar
