// push_box, loaded from its .so, in closed loop with the simulator: read_laser -> detect_box ->
// push_box (+ localize) on a robot with motion control. One robot moves a light box to its goal
// pose; it cannot move the heavy one; bad parameters. Two pushers: test/integration/cli_test.
#include <gtest/gtest.h>

#include <cmath>

#include "comutar/sim/simulator.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

const char* kRobot = R"({"id": "r", "resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1}, "energy": {"capacity": 100}, "position": {}},
  "actions": [{"name": "laser", "action": "read_laser", "params": {"rate_hz": 10, "beams": 181}},
              {"name": "localize", "action": "localize"},
              {"name": "detect", "action": "detect_box", "params": {"face_length": 1.2, "depth": 0.6}},
              {"name": "push", "action": "push_box", "params": {"goal_x": 3.0, "goal_y": 0.0, "goal_theta": 0.0}}]})";

class PushBoxTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* p : {"comutar_read_laser", "comutar_localize", "comutar_detect_box"}) {
      ASSERT_TRUE(loader.load(test::plugin_file(p)).ok());
    }
    ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  }

  // Runs the robot for `seconds` against a 0.6 x 1.2 box of `mass` kg; returns the box.
  sim::Obstacle run(double mass, double seconds, double* progress) {
    char world[512];
    std::snprintf(world, sizeof world, R"({"bounds": [-3, 6, -3, 3],
      "boxes": [{"id": "big", "x": 0, "y": 0, "length": 0.6, "width": 1.2, "mass": %g, "friction": 0.8}]})", mass);
    auto w = sim::parse_world(world);
    EXPECT_TRUE(w.ok());
    sim::Simulator simulator(*w, 0.05, 1);
    EXPECT_TRUE(simulator.add_robot({"r", {-0.9, 0.0, 0.0}}).ok());
    auto robot = test::compose(kRobot, catalog, dir, simulator.devices("r"));
    MotionSettings m;
    m.window.horizon_steps = 10;
    robot->enable_motion(m);
    EXPECT_TRUE(robot->activate("push", 0.0).ok());
    while (simulator.time() < seconds) {
      simulator.step();
      robot->step(simulator.time());
    }
    *progress = robot->progress("push");
    robot->shutdown(simulator.time());
    return *simulator.box("big");
  }

  Catalog catalog;
  PluginLoader loader{catalog};
  test::Directory dir;
};

TEST_F(PushBoxTest, PushesALightBoxToItsGoalPose) {
  double progress = 0;
  const sim::Obstacle box = run(1.0, 60.0, &progress);
  EXPECT_NEAR(box.x, 3.0, 0.1);
  EXPECT_NEAR(box.y, 0.0, 0.1);
  EXPECT_NEAR(box.theta, 0.0, 5 * M_PI / 180);
  EXPECT_DOUBLE_EQ(progress, 1.0);
}

TEST_F(PushBoxTest, CannotMoveTheHeavyBoxAlone) {
  double progress = 1;
  const sim::Obstacle box = run(5.0, 20.0, &progress);
  EXPECT_NEAR(box.x, 0.0, 1e-9);
  EXPECT_LT(progress, 0.01) << "only the detection's noise";
}

TEST_F(PushBoxTest, RefusesAPushSpeedAboveItsLimit) {
  auto r = Robot::compose(test::robot_manifest(R"({"id": "r", "resources": {"cpu": {"capacity": 1}},
    "actions": [{"name": "p", "action": "push_box", "params": {"push_speed": 0.5, "max_push_speed": 0.2}}]})"),
                          catalog, dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("push_speed exceeds max_push_speed"), std::string::npos) << r.error().message();
}

}  // namespace
}  // namespace comutar
