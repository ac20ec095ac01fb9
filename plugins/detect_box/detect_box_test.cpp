// detect_box, loaded from its .so, on scans the simulator's laser takes of a real box: the pose
// it reports against the ground truth, with a teammate occluding part of the face, with the box
// turned, and nothing when no box is in view.
#include <gtest/gtest.h>

#include <cmath>

#include "comutar/sim/simulator.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

const char* kRobot = R"({"id": "%s", "resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1},
                          "energy": {"capacity": 100}, "position": {}},
  "actions": [{"name": "laser", "action": "read_laser", "params": {"rate_hz": 10, "beams": 181}},
              {"name": "detect", "action": "detect_box", "params": {"face_length": 1.2, "depth": 0.6, "box_id": "big"}}]})";

class DetectBoxTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
    ASSERT_TRUE(loader.load(test::plugin_file("comutar_read_laser")).ok());
  }

  // Puts robots in a world with one 0.6 x 1.2 box and returns what each robot's detect_box saw.
  std::vector<std::optional<BoxPose>> look(const sim::Obstacle& box, const std::vector<Pose2D>& robots,
                                           const std::string& extra_obstacles = "") {
    char world[1024];
    std::snprintf(world, sizeof world, R"({"bounds": [-6, 6, -6, 6], "obstacles": [%s],
      "boxes": [{"id": "big", "x": %.17g, "y": %.17g, "theta": %.17g, "length": 0.6, "width": 1.2}]})",
                  extra_obstacles.c_str(), box.x, box.y, box.theta);
    auto w = sim::parse_world(world);
    EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message());
    sim::Simulator simulator(*w, 0.05, 1);
    std::vector<std::unique_ptr<Robot>> composed;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      const std::string id = "r" + std::to_string(i);
      EXPECT_TRUE(simulator.add_robot({id, robots[i]}).ok());
      char json[2048];
      std::snprintf(json, sizeof json, kRobot, id.c_str());
      composed.push_back(test::compose(json, catalog, dir, simulator.devices(id)));
      EXPECT_TRUE(composed.back()->activate("detect", 0.0).ok());
    }
    std::vector<std::optional<BoxPose>> seen;
    for (auto& r : composed) {
      r->step(0.1);
      r->step(0.2);  // the laser's sample reaches detect_box on the next tick
      auto s = r->latest("detect", "box");
      seen.push_back(s ? std::optional<BoxPose>(*s->get<BoxPose>()) : std::nullopt);
    }
    for (auto& r : composed) r->shutdown(1.0);
    return seen;
  }

  Catalog catalog;
  PluginLoader loader{catalog};
  test::Directory dir;
};

void expect_pose(const std::optional<BoxPose>& seen, double x, double y, double theta, const char* what) {
  ASSERT_TRUE(seen.has_value()) << what;
  EXPECT_NEAR(seen->pose.x, x, 0.02) << what;
  EXPECT_NEAR(seen->pose.y, y, 0.03) << what;
  EXPECT_NEAR(std::remainder(seen->pose.theta - theta, 2 * M_PI), 0.0, 0.02) << what;
  EXPECT_EQ(seen->box_id, "big");
  EXPECT_DOUBLE_EQ(seen->width, 1.2);
}

TEST_F(DetectBoxTest, FindsTheBoxFromBothPushingPositions) {
  sim::Obstacle box;
  box.x = 1.0;
  box.y = 0.0;
  // Two robots touching the -x face side by side: each sees its own outer corner, while the
  // teammate hides the rest of the face.
  auto seen = look(box, {{0.45, 0.3, 0.0}, {0.45, -0.3, 0.0}});
  expect_pose(seen[0], 1.0, 0.0, 0.0, "left robot");
  expect_pose(seen[1], 1.0, 0.0, 0.0, "right robot");
}

TEST_F(DetectBoxTest, FindsATurnedBoxFromAfar) {
  sim::Obstacle box;
  box.x = 2.0;
  box.y = 1.0;
  box.theta = 0.25;
  auto seen = look(box, {{0.0, 0.5, 0.2}}, R"({"id": "post", "shape": "circle", "x": -2, "y": 3, "radius": 0.3})");
  expect_pose(seen[0], 2.0, 1.0, 0.25, "whole face in view");
}

// Fig. 6 under packet loss: one pusher reached the face first and stands at its place; the other,
// awarded later, looks at the box past its teammate's body. A piece of that round body's outline
// is straight within the line tolerance, nearer than the face; it must not be taken for the face.
TEST_F(DetectBoxTest, DoesNotTakeATeammatesBodyForTheFace) {
  sim::Obstacle box;
  box.theta = 0.08;
  auto seen = look(box, {{-0.63, 0.306, 0.03}, {-0.87, -0.297, 0.23}});
  expect_pose(seen[1], 0.0, 0.0, 0.08, "the late pusher");
}

TEST_F(DetectBoxTest, ReportsNothingWithoutABoxAhead) {
  sim::Obstacle box;
  box.x = -4.0;  // behind the robot
  box.y = 0.0;
  auto seen = look(box, {{3.0, 0.0, 0.0}});
  EXPECT_FALSE(seen[0].has_value()) << "only walls ahead (longer than the face) and the box behind";
}

}  // namespace
}  // namespace comutar
