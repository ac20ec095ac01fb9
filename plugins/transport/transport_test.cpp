// transport, loaded from its .so: declarations, its corridor constraint, bad waypoints.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace comutar {
namespace {

TEST(Transport, DeclaresItsTaskInputAndCorridor) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  const ActionFactory* f = catalog.find_action("transport");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->manifest.tasks, std::vector<std::string>{"transport"});
  ASSERT_EQ(f->manifest.inputs.size(), 1u);
  EXPECT_EQ(f->manifest.inputs[0].type, "robot-pose");
  ASSERT_TRUE(loader.load(test::plugin_file("comutar_localize")).ok());
  test::Directory dir;
  test::ScriptedOdometry odom;
  auto r = test::compose(R"({"id": "r", "resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1}, "position": {}},
    "actions": [{"name": "loc", "action": "localize"},
                {"name": "t", "action": "transport", "params": {"corridor": 1}},
                {"name": "far", "action": "transport", "params": {"producer_x": 50, "consumer_x": 60, "corridor": 1}}]})",
                         catalog, dir, Devices{nullptr, &odom, nullptr});
  ASSERT_TRUE(r->admit("t", 0).ok());
  Admission far = r->can_admit("far", 0);
  EXPECT_FALSE(far.admitted()) << "two corridors 45 m apart do not intersect";
}

TEST(Transport, RefusesCoincidentWaypoints) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  test::Directory dir;
  auto r = Robot::compose(test::robot_manifest(R"({"id": "r", "resources": {"cpu": {"capacity": 1}, "position": {}},
    "actions": [{"name": "t", "action": "transport", "params": {"producer_x": 1, "consumer_x": 1.1}}]})"),
                          catalog, dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("closer than the tolerance"), std::string::npos) << r.error().message();
}

}  // namespace
}  // namespace comutar
