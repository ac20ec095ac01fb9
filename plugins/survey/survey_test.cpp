// survey, loaded from its .so: coverage progress from poses, no position constraint, bad areas.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace comutar {
namespace {

TEST(Survey, CoverageGrowsWithTheCellsPassedAndConstrainsNoPosition) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  ASSERT_TRUE(loader.load(test::plugin_file("comutar_localize")).ok());
  const ActionFactory* f = catalog.find_action("survey");
  ASSERT_NE(f, nullptr);
  for (const auto& c : f->manifest.constraints) EXPECT_NE(c.kind, "position") << "survey constrains velocity, not position";
  test::Directory dir;
  test::ScriptedOdometry odom;
  auto r = test::compose(R"({"id": "r", "resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1}},
    "actions": [{"name": "loc", "action": "localize", "params": {"rate_hz": 100}},
                {"name": "s", "action": "survey", "params": {"x0": 0, "x1": 4, "y0": 0, "y1": 1, "cell": 0.5, "sensing_radius": 0.5}}]})",
                         catalog, dir, Devices{nullptr, &odom, nullptr});
  ASSERT_TRUE(r->activate("s", 0).ok());
  odom.current = {0.25, 0.25, 0};
  r->step(0.0);
  r->step(0.01);
  // After one pose only the cells around it are covered; sweeping along x covers the rest.
  const double first = r->progress("s");
  EXPECT_GT(first, 0.0);
  EXPECT_LT(first, 0.5);
  double t = 0.02;
  for (double x = 0.25; x <= 3.75; x += 0.25, t += 0.01) {
    odom.current = {x, 0.5, 0};
    r->step(t);
    r->step(t += 0.01);
  }
  EXPECT_DOUBLE_EQ(r->progress("s"), 1.0) << "every cell of the 4 m x 1 m strip was passed";
}

TEST(Survey, RefusesAnAreaOfZeroSize) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  test::Directory dir;
  auto r = Robot::compose(test::robot_manifest(R"({"id": "r", "resources": {"cpu": {"capacity": 1}},
    "actions": [{"name": "s", "action": "survey", "params": {"x0": 2, "x1": 2}}]})"),
                          catalog, dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("zero or negative size"), std::string::npos) << r.error().message();
}

}  // namespace
}  // namespace comutar
