// Position feasibility: the dynamic window, FCL collision checks over the horizon, the
// actions' admissible region, the best command, and conflicts (Figs. 1-2).
#include <gtest/gtest.h>

#include <cmath>

#include "feasibility/position_feasibility.hpp"

namespace comutar {
namespace {

// Prefers going fast toward +x.
double forward(const MotionCandidate& c) { return c.path.back().x; }

TEST(PositionFeasibility, ChecksTheFootprintAgainstCirclesAndBoxes) {
  PositionFeasibility f(0.2);
  f.set_obstacles({{ObstacleShape::Kind::kCircle, 2, 0, 0.5}, {ObstacleShape::Kind::kBox, 0, 3, 0, 2, 1, 0}});
  EXPECT_EQ(f.obstacle_count(), 2u);
  EXPECT_FALSE(f.collides({0, 0, 0}));
  EXPECT_TRUE(f.collides({1.4, 0, 0})) << "0.2 + 0.5 > 0.6";
  EXPECT_FALSE(f.collides({1.2, 0, 0}));
  EXPECT_TRUE(f.collides({0.9, 2.4, 0})) << "within 0.2 of the box's face at y = 2.5";
  EXPECT_FALSE(f.collides({0, 2.2, 0}));
  EXPECT_FALSE(f.collides({1.3, 3.4, 0})) << "beyond the box's end at x = 1";
}

TEST(PositionFeasibility, SamplesTheDynamicWindowWithinTheLimits) {
  PositionFeasibility f(0.2);
  KinematicLimits lim;  // 0.5 m/s, 1.5 rad/s, 1 m/s^2, 3 rad/s^2
  DynamicWindowOptions win;
  auto r = f.evaluate({0, 0, 0}, 0.0, 0.0, lim, win, Region::everywhere(), forward);
  EXPECT_EQ(r.sampled, 225u);
  EXPECT_EQ(r.admissible, 225u);
  ASSERT_TRUE(r.best.has_value());
  EXPECT_NEAR(r.best->v, 0.1, 1e-9) << "from rest, 1 m/s^2 over 0.1 s";
  EXPECT_NEAR(r.best->w, 0.0, 1e-9);
  EXPECT_EQ(r.best->path.size(), 10u);
  auto fast = f.evaluate({0, 0, 0}, 0.5, 0.0, lim, win, Region::everywhere(), forward);
  EXPECT_NEAR(fast.best->v, 0.5, 1e-9) << "never above the limit";
}

TEST(PositionFeasibility, AvoidsObstaclesOnThePath) {
  PositionFeasibility f(0.2);
  f.set_obstacles({{ObstacleShape::Kind::kCircle, 1.6, 0, 0.3}});
  KinematicLimits lim;
  DynamicWindowOptions win;
  win.horizon_steps = 40;  // 4 s ahead
  auto r = f.evaluate({0, 0, 0}, 0.5, 0.0, lim, win, Region::everywhere(), forward);
  EXPECT_GT(r.blocked, 0u) << "straight ahead runs into the obstacle";
  ASSERT_TRUE(r.best.has_value());
  EXPECT_GT(std::abs(r.best->w), 0.2) << "the best admissible command turns away";
  for (const Pose2D& p : r.best->path) EXPECT_FALSE(f.collides(p));
  // Too close and too fast to turn away in time: every candidate is blocked.
  f.set_obstacles({{ObstacleShape::Kind::kCircle, 0.9, 0, 0.3}});
  EXPECT_TRUE(f.evaluate({0, 0, 0}, 0.5, 0.0, lim, win, Region::everywhere(), forward).conflict());
}

// A robot already inside the safety margin of an obstacle (a command that arrived late, across
// processes) is not frozen: the candidates that do not bring it nearer stay admissible, the
// others are blocked, and it can drive out. Before, every candidate's first pose touched the
// inflated footprint and the robot stood there for ever with 100 % of candidates blocked.
TEST(PositionFeasibility, ARobotInsideTheMarginCanDriveOut) {
  PositionFeasibility f(0.2, 0.05);
  f.set_obstacles({{ObstacleShape::Kind::kCircle, 0.5, 0, 0.27}});  // 3 cm from the bare footprint
  ASSERT_TRUE(f.collides({0, 0, 0})) << "inside the margin";
  KinematicLimits lim;
  DynamicWindowOptions win;
  win.horizon_steps = 20;
  auto r = f.evaluate({0, 0, 0}, 0.0, 0.0, lim, win, Region::everywhere(), forward);
  EXPECT_FALSE(r.conflict()) << r.blocked << " of " << r.sampled << " blocked";
  EXPECT_GT(r.blocked, 0u) << "driving on toward the obstacle stays blocked";
  ASSERT_TRUE(r.best.has_value());
  const auto gap = [](const Pose2D& p) { return std::hypot(p.x - 0.5, p.y) - 0.27 - 0.2; };
  for (const Pose2D& p : r.best->path) EXPECT_GE(gap(p), 0.03 - 2e-3) << "never nearer than it was";
  // Turned away, it leaves at speed: the best candidate ends farther from the obstacle.
  auto away = f.evaluate({0, 0, M_PI}, 0.3, 0.0, lim, win, Region::everywhere(),
                         [](const MotionCandidate& c) { return -c.path.back().x; });
  ASSERT_TRUE(away.best.has_value());
  EXPECT_GT(gap(away.best->path.back()), 0.1);
}

TEST(PositionFeasibility, StaysInTheRegionTheActionsAdmitAndReportsConflicts) {
  PositionFeasibility f(0.2);
  KinematicLimits lim;
  DynamicWindowOptions win;
  // A surveillance action keeps the robot in y in [-0.05, 0.05] (Fig. 1): only straight-ish lines.
  Region corridor = Region::box(-10, 10, -0.05, 0.05);
  auto r = f.evaluate({0, 0, 0}, 0.5, 0.0, lim, win, corridor, forward);
  ASSERT_TRUE(r.best.has_value());
  EXPECT_GT(r.outside, 0u);
  for (const Pose2D& p : r.best->path) EXPECT_TRUE(corridor.contains(p.x, p.y));
  // A keep-out disc ahead (avoid_obstacle's constraint) and the corridor: nothing is admissible
  // at full speed -> a conflict the runtime must resolve by stalling an action.
  Region blocked = corridor.intersect(Region::everywhere().keep_out({0.6, 0, 0.3}));
  auto c = f.evaluate({0, 0, 0}, 0.5, 0.0, lim, win, blocked, forward);
  EXPECT_TRUE(c.conflict());
  EXPECT_EQ(c.admissible, 0u);
}

TEST(PositionFeasibility, CandidatesNearThePoseSkipNoCheckThatWouldFail) {
  // Obstacles and keep-out discs within the horizon's reach, some near the start: the checks a
  // candidate skips because it stays within the pose's clearance must not let a bad one in.
  PositionFeasibility f(0.2);
  f.set_obstacles({{ObstacleShape::Kind::kCircle, 1.0, 0.3, 0.25},
                   {ObstacleShape::Kind::kBox, 0.4, -0.9, 0.5, 1.5, 0.3, 0.4},
                   {ObstacleShape::Kind::kCircle, -0.8, 0.6, 0.2}});
  Region region = Region::box(-1.5, 1.6, -1.2, 1.1);
  region.keep_out({0.5, 0.7, 0.3}).keep_out({-0.4, -0.6, 0.25});
  KinematicLimits lim;
  lim.allow_reverse = true;
  DynamicWindowOptions win;
  win.horizon_steps = 30;
  std::size_t checked = 0;
  for (const Pose2D& start : {Pose2D{0, 0, 0}, Pose2D{0.2, 0.1, 1.0}, Pose2D{-0.3, 0.2, -2.0}}) {
    for (double v : {-0.3, 0.0, 0.3, 0.5}) {
      auto r = f.evaluate(start, v, 0.5, lim, win, region, forward, [&](const MotionCandidate& c) {
        for (const Pose2D& p : c.path) {
          EXPECT_TRUE(region.contains(p.x, p.y)) << p.x << ", " << p.y;
          EXPECT_FALSE(f.collides(p)) << p.x << ", " << p.y;
        }
        ++checked;
        return true;
      });
      EXPECT_EQ(r.sampled, r.outside + r.blocked + r.admissible);
    }
  }
  EXPECT_GT(checked, 100u) << "enough candidates get through to check";
}

}  // namespace
}  // namespace comutar
