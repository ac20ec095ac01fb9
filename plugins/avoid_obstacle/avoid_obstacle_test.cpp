// avoid_obstacle, loaded from its .so: its keep-out region follows the obstacles it receives.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace comutar {
namespace {

TEST(AvoidObstacle, KeepOutRegionFollowsObstaclesAndExpires) {
  Catalog catalog;
  PluginLoader loader(catalog);
  for (const std::string p : {"comutar_read_laser", "comutar_detect_obstacle"}) {
    ASSERT_TRUE(loader.load(test::plugin_file(p)).ok());
  }
  ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  const ActionFactory* f = catalog.find_action("avoid_obstacle");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->manifest.tasks, std::vector<std::string>{"avoid-obstacles"});

  test::Directory dir;
  test::ScriptedRangeSensor sensor;
  sensor.next.range_min = 0.1F;
  sensor.next.range_max = 5.0F;
  sensor.next.angle_increment = 0.01F;
  sensor.next.ranges = {1.0F, 1.0F, 1.0F};
  auto r = test::compose(R"({"id": "r", "resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1},
                              "energy": {"capacity": 100}, "position": {}},
    "actions": [{"name": "laser", "action": "read_laser"},
                {"name": "detect", "action": "detect_obstacle"},
                {"name": "avoid", "action": "avoid_obstacle", "params": {"robot_radius": 0.3, "safety_margin": 0.2, "memory": 0.5}}]})",
                         catalog, dir, Devices{&sensor, nullptr, nullptr});
  ASSERT_TRUE(r->activate("avoid", 0).ok());
  auto position = [&](Time t) {
    for (const auto& u : r->ledger().usage(t)) {
      if (u.resource == "position") return std::get<Region>(u.load);
    }
    return Region::nowhere();
  };
  EXPECT_TRUE(position(0).contains(1.0, 0.0)) << "no obstacle seen yet";
  r->step(0.1);
  r->step(0.2);
  EXPECT_FALSE(position(0.2).contains(1.0, 0.0));
  EXPECT_FALSE(position(0.2).contains(1.4, 0.0)) << "inflated by radius and margin";
  EXPECT_TRUE(position(0.2).contains(2.0, 0.0));
  EXPECT_TRUE(position(5.0).contains(1.0, 0.0)) << "forgotten after `memory` seconds";
  EXPECT_GT(r->manifest_of("avoid") ? 1 : 0, 0);
}

}  // namespace
}  // namespace comutar
