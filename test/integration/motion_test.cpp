// Real plugins driving a simulated robot through the runtime's motion control: position
// constraints intersected, candidates checked with FCL, commands to the drive (Figs. 7-8).
#include <gtest/gtest.h>

#include <cmath>

#include "comutar/sim/simulator.hpp"
#include "robot/robot.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

const char* kWorld = R"({"name": "fig7", "bounds": [-8, 8, -6, 6],
  "obstacles": [{"id": "a", "shape": "circle", "x": -1.5, "y": 0.2, "radius": 0.4},
                {"id": "b", "shape": "box", "x": 2.5, "y": -0.2, "length": 0.8, "width": 0.8}]})";

const char* kRobot = R"({
  "id": "r1",
  "kinematics": {"max_linear_velocity": 0.5, "max_angular_velocity": 1.5, "max_linear_acceleration": 1.0,
                 "max_angular_acceleration": 3.0},
  "footprint": {"shape": "circle", "radius": 0.2},
  "resources": {"bandwidth": {"capacity": 100}, "cpu": {"capacity": 2}, "energy": {"capacity": 50}, "position": {}},
  "actions": [
    {"name": "laser", "action": "read_laser", "params": {"rate_hz": 10, "beams": 181}},
    {"name": "localize", "action": "localize", "params": {"rate_hz": 20}},
    {"name": "detect", "action": "detect_obstacle"},
    {"name": "avoid", "action": "avoid_obstacle", "params": {"robot_radius": 0.2, "safety_margin": 0.1, "memory": 0.5}},
    {"name": "transport", "action": "transport", "params": {"trips": 1, "corridor": 3}},
    {"name": "survey", "action": "survey", "params": {"x0": -3, "x1": 3, "y0": -3, "y1": 3, "sensing_radius": 1.0}},
    {"name": "slow_survey", "action": "survey", "params": {"x0": -3, "x1": 3, "y0": -3, "y1": 3, "max_speed": 0.05}},
    {"name": "creep_survey", "action": "survey", "params": {"x0": -3, "x1": 3, "y0": -3, "y1": 3, "max_speed": 0.02}},
    {"name": "box", "action": "region_demand", "params": {"x0": 4, "x1": 6, "y0": -1, "y1": 1}}
  ]})";

class MotionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* p : {"comutar_read_laser", "comutar_localize", "comutar_detect_obstacle", "comutar_avoid_obstacle",
                          "comutar_transport", "comutar_survey"}) {
      ASSERT_TRUE(loader.load(test::plugin_file(p)).ok()) << p;
    }
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_demands")).ok());
    world = sim::parse_world(kWorld).value();
    simulator = std::make_unique<sim::Simulator>(world, 0.05, 3);
    sim::RobotSpec body{"r1", {-5, 0, 0}};
    ASSERT_TRUE(simulator->add_robot(body).ok());
    robot = test::compose(kRobot, catalog, dir, simulator->devices("r1"));
    ASSERT_TRUE(robot);
    MotionSettings m;
    m.footprint_radius = 0.2;
    for (const auto& o : world.obstacles) {
      m.map.push_back({o.shape == sim::Obstacle::Shape::kCircle ? ObstacleShape::Kind::kCircle : ObstacleShape::Kind::kBox,
                       o.x, o.y, o.radius, o.length, o.width, o.theta});
    }
    robot->enable_motion(m);
  }
  // Clearance between the robot's footprint and the nearest obstacle (negative: collision).
  double clearance() const {
    const Pose2D p = *simulator->pose("r1");
    double best = 1e9;
    for (const auto& o : world.obstacles) {
      if (o.shape == sim::Obstacle::Shape::kCircle) {
        best = std::min(best, std::hypot(p.x - o.x, p.y - o.y) - o.radius - 0.2);
      } else {
        const double qx = std::clamp(p.x, o.x - o.length / 2, o.x + o.length / 2);
        const double qy = std::clamp(p.y, o.y - o.width / 2, o.y + o.width / 2);
        best = std::min(best, std::hypot(p.x - qx, p.y - qy) - 0.2);
      }
    }
    return best;
  }
  void tick() {
    simulator->step();
    robot->step(simulator->time());
  }

  Catalog catalog;
  PluginLoader loader{catalog};
  test::Directory dir;
  sim::WorldSpec world;
  std::unique_ptr<sim::Simulator> simulator;
  std::unique_ptr<Robot> robot;
};

TEST_F(MotionTest, TransportsAroundObstaclesWithoutCollision) {
  ASSERT_TRUE(robot->activate("localize", 0).ok());
  ASSERT_TRUE(robot->activate("transport", 0).ok());
  ASSERT_TRUE(robot->activate("avoid", 0).ok());
  double min_clearance = 1e9;
  while (simulator->time() < 90 && robot->progress("transport") < 1.0) {
    tick();
    min_clearance = std::min(min_clearance, clearance());
  }
  EXPECT_DOUBLE_EQ(robot->progress("transport"), 1.0) << "reached (5, 0) by t=" << simulator->time()
                                                        << ", pose x=" << simulator->pose("r1")->x;
  EXPECT_GT(min_clearance, 0.0) << "the footprint never touched an obstacle";
  EXPECT_LT(simulator->time(), 60.0);
}

TEST_F(MotionTest, AddingSurveyWhileTransportingDriftsOffTheLineAndBothProgress) {
  ASSERT_TRUE(robot->activate("localize", 0).ok());
  ASSERT_TRUE(robot->activate("transport", 0).ok());
  ASSERT_TRUE(robot->activate("avoid", 0).ok());
  while (simulator->time() < 3) tick();
  const double transport_before = robot->progress("transport");
  ASSERT_TRUE(robot->activate("survey", simulator->time()).ok()) << "its constraints intersect: the robot multitasks";
  double max_offset = 0;
  double min_clearance = 1e9;
  while (simulator->time() < 40) {
    tick();
    max_offset = std::max(max_offset, std::abs(simulator->pose("r1")->y));
    min_clearance = std::min(min_clearance, clearance());
  }
  EXPECT_GT(max_offset, 0.5) << "survey pulls the robot off the waypoint line";
  EXPECT_LE(max_offset, 3.0 + 0.2 + 1e-6) << "but never out of transport's corridor";
  EXPECT_GT(robot->progress("survey"), 0.2);
  EXPECT_GE(robot->progress("transport"), transport_before);
  EXPECT_GT(min_clearance, 0.0);
}

TEST_F(MotionTest, ConflictStallsTheLowerPriorityAction) {
  ASSERT_TRUE(robot->activate("localize", 0).ok());
  ASSERT_TRUE(robot->activate("transport", 0).ok());
  for (int i = 0; i < 40; ++i) tick();
  ASSERT_GT(robot->last_motion().v, 0.4);
  // Admitted last: a 0.6 m box around the robot, which at 0.5 m/s cannot stay in it over the
  // horizon (it cannot brake hard enough within one control period). No candidate satisfies
  // both: the box, which asks for no motion, is stalled; transport goes on.
  const Pose2D at = *simulator->pose("r1");
  ASSERT_TRUE(robot->configure_for_task("box", TaskSpec{"hold", "", Parameters({{"x0", at.x - 0.3}, {"x1", at.x + 0.3},
                                                                                  {"y0", at.y - 0.3}, {"y1", at.y + 0.3}})})
                  .ok());
  ASSERT_TRUE(robot->activate("box", simulator->time()).ok());
  for (int i = 0; i < 10; ++i) tick();
  const MotionReport& m = robot->last_motion();
  EXPECT_EQ(m.stalled, std::vector<std::string>{"box"});
  EXPECT_TRUE(m.stopped_because.empty()) << m.stopped_because;
  EXPECT_GT(m.v, 0.0);
  ASSERT_FALSE(robot->stall_log().empty());
  EXPECT_EQ(robot->stall_log().front().second, "box");
}

TEST_F(MotionTest, ARobotOutsideItsRegionDrivesTowardIt) {
  ASSERT_TRUE(robot->activate("localize", 0).ok());
  ASSERT_TRUE(robot->activate("transport", 0).ok());
  // Intersecting the corridor, far ahead of the robot at x = -5: it may not be reached within
  // the horizon, but every candidate that gets nearer is admissible.
  ASSERT_TRUE(robot->activate("box", 0).ok());
  for (int i = 0; i < 40; ++i) tick();
  EXPECT_TRUE(robot->last_motion().stalled.empty());
  EXPECT_GT(simulator->pose("r1")->x, -5.0 + 0.5);
}

// The issue's silent deadlock: a goal outside the ∩ of the position constraints parks the robot at
// the region's edge with nothing stalled. It must say so: the motion report carries how long and
// why, from report_still_after on.
TEST_F(MotionTest, ARobotParkedByItsRegionsSaysSo) {
  ASSERT_TRUE(robot->activate("localize", 0).ok());
  ASSERT_TRUE(robot->activate("transport", 0).ok());  // toward (5, 0)
  ASSERT_TRUE(robot->configure_for_task("box", TaskSpec{"hold", "", Parameters({{"x0", -4.5}, {"x1", -3.5},
                                                                               {"y0", -1.0}, {"y1", 1.0}})})
                  .ok());
  ASSERT_TRUE(robot->activate("box", 0).ok());  // admitted: the regions intersect; the goal is outside
  while (simulator->time() < 20) tick();
  const MotionReport& m = robot->last_motion();
  EXPECT_TRUE(m.stalled.empty()) << "no conflict: every candidate that stays is admissible";
  EXPECT_TRUE(robot->stall_log().empty());
  EXPECT_LT(simulator->pose("r1")->x, -3.3) << "held by the region";
  EXPECT_GT(m.still_for, 10.0) << m.still_because;
  EXPECT_NE(m.still_because.find("none gets it anywhere"), std::string::npos) << m.still_because;
  // Released, the robot moves on and is no longer still.
  ASSERT_TRUE(robot->release("box", simulator->time()).ok());
  for (int i = 0; i < 40; ++i) tick();
  EXPECT_EQ(robot->last_motion().still_for, 0.0);
  EXPECT_GT(simulator->pose("r1")->x, -3.3);
}

// Covering 0.1 m must take less than report_still_after to count as moving: a robot creeping more
// slowly (here a survey capped at 0.02 m/s; across processes, a drive jittering at a region's edge)
// gets nowhere and says so, while one at 0.05 m/s is moving.
TEST_F(MotionTest, ARobotCreepingSlowerThanTheThresholdIsStillAndASlowOneIsNot) {
  ASSERT_TRUE(robot->activate("localize", 0).ok());
  ASSERT_TRUE(robot->activate("creep_survey", 0).ok());
  const Pose2D start = *simulator->pose("r1");
  while (simulator->time() < 15) tick();
  const Pose2D end = *simulator->pose("r1");
  EXPECT_GT(std::hypot(end.x - start.x, end.y - start.y), 0.15) << "it does creep";
  EXPECT_GT(robot->last_motion().still_for, 10.0) << "creeping is not moving";
  ASSERT_TRUE(robot->release("creep_survey", simulator->time()).ok());
  ASSERT_TRUE(robot->activate("slow_survey", simulator->time()).ok());
  // Its first 0.1 m at 0.05 m/s (2 s, from an anchor up to 3 s old) ends the episode; from then on
  // it is moving.
  const double from = simulator->time();
  while (simulator->time() < from + 6) tick();
  double longest = 0.0;
  while (simulator->time() < from + 20) {
    tick();
    longest = std::max(longest, robot->last_motion().still_for);
  }
  EXPECT_LT(longest, MotionSettings{}.report_still_after) << "0.05 m/s is moving";
}

TEST_F(MotionTest, VelocitySpaceConstraintsIntersectAndAnEmptyOneIsStalled) {
  ASSERT_TRUE(robot->activate("localize", 0).ok());
  ASSERT_TRUE(robot->activate("transport", 0).ok());
  for (int i = 0; i < 60; ++i) tick();
  ASSERT_GT(robot->last_motion().v, 0.4) << "transport alone drives at full speed";
  // A survey whose sensor allows 0.05 m/s: from 0.5 m/s the dynamic window (one control period
  // of deceleration) holds no such candidate. The survey, admitted last, is stalled.
  ASSERT_TRUE(robot->activate("slow_survey", simulator->time()).ok());
  tick();
  const MotionReport& m = robot->last_motion();
  EXPECT_EQ(m.stalled, std::vector<std::string>{"slow_survey"});
  EXPECT_GT(m.v, 0.3) << "transport goes on";
  ASSERT_FALSE(robot->stall_log().empty());
  EXPECT_EQ(robot->stall_log().back().second, "slow_survey");
  // With the robot stopped first, the same limit intersects with transport: it slows down.
  ASSERT_TRUE(robot->release("slow_survey", simulator->time()).ok());
  ASSERT_TRUE(robot->release("transport", simulator->time()).ok());
  for (int i = 0; i < 20; ++i) tick();
  ASSERT_TRUE(robot->activate("transport", simulator->time()).ok());
  ASSERT_TRUE(robot->activate("slow_survey", simulator->time()).ok());
  double fastest = 0;
  for (int i = 0; i < 60; ++i) {
    tick();
    fastest = std::max(fastest, robot->last_motion().v);
    EXPECT_TRUE(robot->last_motion().stalled.empty());
  }
  EXPECT_GT(fastest, 0.0);
  EXPECT_LE(fastest, 0.05 + 1e-9) << "the ∩ of the velocity constraints holds";
  EXPECT_GT(robot->last_motion().refused, 0u);
}

// A pose that never comes: transport's input fed from a teammate that has sent nothing.
struct SilentFeed final : InputFeed {
  std::optional<Sample> latest() const override { return std::nullopt; }
  std::string describe() const override { return "nobody/localize/pose"; }
};

TEST_F(MotionTest, RobotStaysPutUnlessAnActionAsksForMotion) {
  for (int i = 0; i < 5; ++i) tick();
  EXPECT_EQ(robot->last_motion().stopped_because, "no active action asks for motion") << "nothing is active";
  {
    // An action that wants to move, and no pose: that is the reason given.
    ASSERT_TRUE(robot->connect_feed("transport", "pose", std::make_shared<SilentFeed>()).ok());
    ASSERT_TRUE(robot->activate("transport", simulator->time()).ok());
    for (int i = 0; i < 5; ++i) tick();
    EXPECT_EQ(robot->last_motion().stopped_because, "no pose estimate");
    ASSERT_TRUE(robot->release("transport", simulator->time()).ok());
    robot->disconnect_feed("transport", "pose");
  }
  ASSERT_TRUE(robot->activate("localize", simulator->time()).ok());
  ASSERT_TRUE(robot->activate("avoid", simulator->time()).ok());  // constrains, but wants no motion
  for (int i = 0; i < 20; ++i) tick();
  EXPECT_EQ(robot->last_motion().stopped_because, "no active action asks for motion");
  EXPECT_NEAR(simulator->pose("r1")->x, -5.0, 1e-9);
}

}  // namespace
}  // namespace comutar
