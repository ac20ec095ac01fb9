// detect_obstacle, loaded from its .so: segmentation of a scan, and its Fig. 2 position constraint.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace comutar {
namespace {

class DetectObstacleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
    ASSERT_TRUE(loader.load(test::plugin_file("comutar_read_laser")).ok());
  }
  Catalog catalog;
  PluginLoader loader{catalog};
  test::Directory dir;
  test::ScriptedRangeSensor sensor;
};

const char* kRobot = R"({"id": "r", "resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1},
                          "energy": {"capacity": 100}, "position": {}},
  "actions": [{"name": "laser", "action": "read_laser", "params": {"rate_hz": 10}},
              {"name": "detect", "action": "detect_obstacle", "params": {"cluster_gap": 0.3, "min_points": 2}},
              {"name": "near", "action": "detect_obstacle",
               "params": {"watch_region": true, "watch_x0": 0, "watch_x1": 1, "watch_y0": 0, "watch_y1": 1, "sensor_range": 2}},
              {"name": "far", "action": "detect_obstacle",
               "params": {"watch_region": true, "watch_x0": 10, "watch_x1": 11, "watch_y0": 0, "watch_y1": 1, "sensor_range": 2}}]})";

TEST_F(DetectObstacleTest, SegmentsAScanIntoCircles) {
  auto r = test::compose(kRobot, catalog, dir, Devices{&sensor, nullptr, nullptr});
  // Origin at (1, 0) facing +x; beams every 0.05 rad. Two groups of returns at 2 m, split by
  // no-returns, and a lone return that is too small to count.
  sensor.next.origin = {1.0, 0.0, 0.0};
  sensor.next.range_min = 0.1F;
  sensor.next.range_max = 5.0F;
  sensor.next.angle_min = -0.1F;
  sensor.next.angle_increment = 0.05F;
  sensor.next.ranges = {2.0F, 2.0F, 2.0F, 0.0F, 9.0F, NAN, 3.0F, 3.0F, 9.0F, 4.0F};
  ASSERT_TRUE(r->activate("detect", 0).ok());
  r->step(0.0);
  r->step(0.1);
  auto s = r->latest("detect", "obstacles");
  ASSERT_TRUE(s.has_value());
  const Obstacles* o = s->get<Obstacles>();
  ASSERT_EQ(o->obstacles.size(), 2u);
  // Beams at -0.1, -0.05 and 0 rad from (1, 0): the centroid of their three returns.
  EXPECT_NEAR(o->obstacles[0].x, 1.0 + 2.0 * (std::cos(-0.1) + std::cos(-0.05) + 1.0) / 3, 1e-3);
  EXPECT_NEAR(o->obstacles[0].y, 2.0 * (std::sin(-0.1) + std::sin(-0.05)) / 3, 1e-3);
  EXPECT_GT(o->obstacles[0].radius, 0.05);
  EXPECT_LT(o->obstacles[0].radius, 0.2);
  EXPECT_NEAR(std::hypot(o->obstacles[1].x - 1.0, o->obstacles[1].y), 3.0, 0.01);
}

TEST_F(DetectObstacleTest, SplitsAWallIntoCirclesOfBoundedRadius) {
  auto r = test::compose(kRobot, catalog, dir, Devices{&sensor, nullptr, nullptr});
  // A wall 2 m ahead seen over +-45 degrees: one long run of returns, about 4 m wide.
  sensor.next.range_min = 0.1F;
  sensor.next.range_max = 8.0F;
  sensor.next.angle_min = static_cast<float>(-M_PI / 4);
  sensor.next.angle_increment = static_cast<float>(M_PI / 2 / 90);
  for (int i = 0; i <= 90; ++i) {
    sensor.next.ranges.push_back(static_cast<float>(2.0 / std::cos(-M_PI / 4 + i * M_PI / 2 / 90)));
  }
  ASSERT_TRUE(r->activate("detect", 0).ok());
  r->step(0.0);
  r->step(0.1);
  const Obstacles* o = r->latest("detect", "obstacles")->get<Obstacles>();
  ASSERT_GE(o->obstacles.size(), 4u) << "a 4 m wall is split into pieces of at most 1 m";
  for (const Circle& c : o->obstacles) {
    EXPECT_LE(c.radius, 1.0 + 1e-9);
    EXPECT_NEAR(c.x, 2.0, 0.1) << "every piece lies on the wall";
  }
}

TEST_F(DetectObstacleTest, WatchedRegionsConstrainPosition) {
  auto r = test::compose(kRobot, catalog, dir, Devices{&sensor, nullptr, nullptr});
  ASSERT_TRUE(r->admit("near", 0).ok());
  Admission far = r->can_admit("far", 0);
  ASSERT_FALSE(far.admitted()) << "cannot stay within 2 m of both regions";
  EXPECT_TRUE(std::any_of(far.refusals.begin(), far.refusals.end(),
                          [](const std::string& s) { return s.find("position@r") != std::string::npos; }));
  EXPECT_TRUE(r->can_admit("detect", 0).admitted()) << "unwatched detection goes anywhere";
}

TEST_F(DetectObstacleTest, RejectsAnEmptyWatchedRegion) {
  auto r = Robot::compose(test::robot_manifest(R"({"id": "r", "resources": {"cpu": {"capacity": 1}, "position": {}},
      "actions": [{"name": "d", "action": "detect_obstacle",
                   "params": {"watch_region": true, "watch_x0": 3, "watch_x1": 1}}]})"),
                          catalog, dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("x1 > x0"), std::string::npos) << r.error().message();
}

}  // namespace
}  // namespace comutar
