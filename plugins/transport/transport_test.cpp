// transport, loaded from its .so: declarations, its corridor constraint, bad waypoints.
#include <gtest/gtest.h>

#include "comutar/testing.hpp"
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

// The SDK's testing header, as a plugin author uses it: the action alone, a fake context, its
// parameters built as the runtime builds them, its cost with and without a pose, what is left.
TEST(Transport, TestedWithTheSdksFakeContext) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  const ActionManifest& m = catalog.find_action("transport")->manifest;
  auto params = testkit::parameters(m, {{"producer_x", std::int64_t{0}}, {"producer_y", 0.0}, {"consumer_x", 4.0},
                                        {"consumer_y", 0.0}, {"trips", std::int64_t{2}}});
  ASSERT_TRUE(params.ok()) << params.error().message();
  EXPECT_FALSE(testkit::parameters(m, {{"tirps", std::int64_t{2}}}).ok()) << "an undeclared name";
  EXPECT_FALSE(testkit::parameters(m, {{"trips", std::int64_t{-1}}}).ok()) << "out of range";
  testkit::FakeContext ctx(m, *params);
  auto action = catalog.create("transport");
  ASSERT_TRUE(action.ok());
  ASSERT_TRUE((*action)->configure(ctx).ok());
  const TaskSpec task{"t1", "transport", *params};
  const double blind = (*action)->cost_estimate(task, ctx);
  RobotPose at;
  at.pose = {0.0, 3.0, 0.0};  // 3 m from the first waypoint
  ctx.set_input_as("pose", at);
  const double seeing = (*action)->cost_estimate(task, ctx);
  EXPECT_DOUBLE_EQ(seeing, 3.0 + 4.0 * 3) << "to the first waypoint, then three legs";
  EXPECT_NE(blind, seeing) << "the pose matters";
  EXPECT_EQ(std::get<std::int64_t>((*action)->remaining(task).at("trips")), 2) << "nothing done yet";
  ASSERT_EQ((*action)->constraints(ctx).size(), m.constraints.size()) << "every declared constraint returned";
}

}  // namespace
}  // namespace comutar
