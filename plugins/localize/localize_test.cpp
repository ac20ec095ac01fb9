// localize, loaded from its .so: start pose composed with odometry.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace comutar {
namespace {

TEST(Localize, ComposesStartPoseWithOdometry) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  test::Directory dir;
  test::ScriptedOdometry odom;
  auto r = test::compose(R"({"id": "r7", "resources": {"bandwidth": {"capacity": 1}, "cpu": {"capacity": 1}},
                             "actions": [{"name": "loc", "action": "localize",
                                          "params": {"start_x": 1, "start_y": 2, "start_theta": 1.5707963267948966}}]})",
                         catalog, dir, Devices{nullptr, &odom, nullptr});
  ASSERT_TRUE(r->activate("loc", 0).ok());
  odom.current = {1.0, 0.0, 0.0};  // one metre forward in the odometry frame
  r->step(0.0);
  auto s = r->latest("loc", "pose");
  ASSERT_TRUE(s.has_value());
  const RobotPose* p = s->get<RobotPose>();
  ASSERT_NE(p, nullptr);
  EXPECT_NEAR(p->pose.x, 1.0, 1e-9);
  EXPECT_NEAR(p->pose.y, 3.0, 1e-9) << "facing +y, forward is +y";
  EXPECT_NEAR(p->pose.theta, M_PI / 2, 1e-9);
  EXPECT_EQ(p->robot_id, "r7");
  EXPECT_EQ(p->frame_id, "map");
  EXPECT_NEAR(p->covariance[0], 1e-4, 1e-12);
}

TEST(Localize, RefusesToStartWithoutOdometry) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  test::Directory dir;
  auto r = test::compose(R"({"id": "r", "resources": {"bandwidth": {"capacity": 1}, "cpu": {"capacity": 1}},
                             "actions": [{"name": "loc", "action": "localize"}]})",
                         catalog, dir);
  Status s = r->activate("loc", 0);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no odometry"), std::string::npos);
}

}  // namespace
}  // namespace comutar
