// export_data and import_data, loaded from their .so files: a box one robot detects in its own
// odometry frame reaches a teammate, whose odometry frame is elsewhere, in that teammate's frame
// (the paper's Fig. 6 reconfiguration: import_data stands in for a halted detect_box).
#include <gtest/gtest.h>

#include <cmath>

#include "comutar/sim/simulator.hpp"
#include "comutar/frames.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

// The input of one robot fed, in process, from another robot's output.
class Feed final : public InputFeed {
 public:
  Feed(const Robot& robot, std::string instance, std::string port)
      : robot_(robot), instance_(std::move(instance)), port_(std::move(port)) {}
  std::optional<Sample> latest() const override { return robot_.latest(instance_, port_); }
  std::string describe() const override { return robot_.id() + "/" + instance_ + "/" + port_; }

 private:
  const Robot& robot_;
  std::string instance_, port_;
};

const char* kResources = R"("resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1}, "energy": {"capacity": 100}})";

class ExportImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* p : {"comutar_read_laser", "comutar_localize", "comutar_detect_box", "comutar_import_data"}) {
      ASSERT_TRUE(loader.load(test::plugin_file(p)).ok()) << p;
    }
    ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok());
  }
  Catalog catalog;
  PluginLoader loader{catalog};
  test::Directory dir;
};

TEST_F(ExportImportTest, ABoxSeenByOneRobotArrivesInTheOthersFrame) {
  auto world = sim::parse_world(R"({"bounds": [-5, 5, -5, 5],
    "boxes": [{"id": "big", "x": 1.0, "y": 0.2, "theta": 0.1, "length": 0.6, "width": 1.2}]})");
  ASSERT_TRUE(world.ok());
  sim::Simulator simulator(*world, 0.05, 1);
  ASSERT_TRUE(simulator.add_robot({"right", {0.0, -0.3, 0.0}}).ok());
  // The exporter's odometry is the world's; its map is the world too (localize from 0).
  auto right = test::compose(std::string(R"({"id": "right", )") + kResources + R"(,
    "actions": [{"name": "laser", "action": "read_laser"}, {"name": "localize", "action": "localize"},
                {"name": "detect", "action": "detect_box"},
                {"name": "export", "action": "export_data", "params": {"type": "box-pose"}}]})",
                             catalog, dir, simulator.devices("right"));
  // The importer's odometry frame sits at (2, -1, 0.5) in the map, as its localize knows.
  const Pose2D odom_in_map{2.0, -1.0, 0.5};
  test::ScriptedOdometry left_odom;
  left_odom.current = comutar::compose(inverse(odom_in_map), {0.0, 0.3, 0.0});  // it stands at (0, 0.3) in the map
  auto left = test::compose(std::string(R"({"id": "left", )") + kResources + R"(,
    "actions": [{"name": "localize", "action": "localize", "params": {"start_x": 2, "start_y": -1, "start_theta": 0.5}},
                {"name": "import", "action": "import_data", "params": {"type": "box-pose"}}]})",
                            catalog, dir, Devices{nullptr, &left_odom, nullptr});
  ASSERT_TRUE(right->activate("export", 0.0).ok()) << "export_data's data input connects to detect_box by its type";
  EXPECT_FALSE(left->activate("import", 0.0).ok()) << "nothing on the importer produces box-pose: it needs a feed";
  ASSERT_TRUE(left->connect_feed("import", "data", std::make_shared<Feed>(*right, "export", "data")).ok());
  ASSERT_TRUE(left->activate("import", 0.0).ok());
  for (int i = 1; i <= 6; ++i) {
    simulator.step();
    right->step(simulator.time());
    left->step(simulator.time());
  }
  auto exported = right->latest("export", "data");
  ASSERT_TRUE(exported.has_value());
  ASSERT_NE(exported->get<BoxPose>(), nullptr);
  EXPECT_EQ(exported->get<BoxPose>()->frame_id, "map");
  EXPECT_NEAR(exported->get<BoxPose>()->pose.x, 1.0, 0.02);
  auto imported = left->latest("import", "data");
  ASSERT_TRUE(imported.has_value());
  const BoxPose* box = imported->get<BoxPose>();
  ASSERT_NE(box, nullptr);
  EXPECT_EQ(box->frame_id, "odom");
  const Pose2D expected = comutar::compose(inverse(odom_in_map), {1.0, 0.2, 0.1});
  EXPECT_NEAR(box->pose.x, expected.x, 0.03);
  EXPECT_NEAR(box->pose.y, expected.y, 0.03);
  EXPECT_NEAR(std::remainder(box->pose.theta - expected.theta, 2 * M_PI), 0.0, 0.02);
  right->shutdown(1.0);
  left->shutdown(1.0);
}

TEST_F(ExportImportTest, RefusesATypeWithoutAPoseAndAWronglyTypedFeed) {
  auto bad = Robot::compose(test::robot_manifest(std::string(R"({"id": "r", )") + kResources + R"(,
    "actions": [{"name": "x", "action": "export_data", "params": {"type": "temperature"}}]})"),
                            catalog, dir);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("cannot re-frame 'temperature'"), std::string::npos) << bad.error().message();
  // A feed of range-data into an importer of box-pose: the samples are not used.
  test::ScriptedOdometry odom;
  auto r = test::compose(std::string(R"({"id": "r", )") + kResources + R"(,
    "actions": [{"name": "localize", "action": "localize"},
                {"name": "import", "action": "import_data", "params": {"type": "box-pose"}}]})",
                         catalog, dir, Devices{nullptr, &odom, nullptr});
  struct WrongFeed final : InputFeed {
    std::optional<Sample> latest() const override { return Sample::of(RangeData{}, 1.0); }
    std::string describe() const override { return "wrong"; }
  };
  ASSERT_TRUE(r->connect_feed("import", "data", std::make_shared<WrongFeed>()).ok());
  EXPECT_FALSE(r->connect_feed("import", "nope", std::make_shared<WrongFeed>()).ok());
  ASSERT_TRUE(r->activate("import", 0.0).ok());
  r->step(0.1);
  r->step(0.2);
  EXPECT_FALSE(r->latest("import", "data").has_value());
  EXPECT_EQ(*r->state("import"), ActionState::kActive) << "a bad feed is ignored, not fatal";
}

}  // namespace
}  // namespace comutar
