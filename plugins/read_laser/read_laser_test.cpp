// read_laser, loaded from its .so: declarations, its φ_comm, and scans at its rate.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace comutar {
namespace {

class ReadLaserTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok()); }
  Catalog catalog;
  PluginLoader loader{catalog};
  test::Directory dir;
  test::ScriptedRangeSensor sensor;
};

TEST_F(ReadLaserTest, DeclaresItsOutputAndResources) {
  const ActionFactory* f = catalog.find_action("read_laser");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(f->manifest.outputs.size(), 1u);
  EXPECT_EQ(f->manifest.outputs[0].type, "range-data");
  EXPECT_TRUE(f->manifest.inputs.empty());
  EXPECT_EQ(f->manifest.constraints.size(), 3u);
}

TEST_F(ReadLaserTest, BandwidthDemandIsRateTimesSampleSize) {
  // 100 Hz x 3125 returns x 32 bit = 10 Mb/s, the paper's a_{i,1}.
  auto r = test::compose(R"({"id": "r", "resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1},
                              "energy": {"capacity": 100}},
                              "actions": [{"name": "l", "action": "read_laser", "params": {"rate_hz": 100, "beams": 3125}},
                                          {"name": "l2", "action": "read_laser", "params": {"rate_hz": 1, "beams": 1}}]})",
                         catalog, dir, Devices{&sensor, nullptr, nullptr});
  Admission a = r->can_admit("l", 0);
  ASSERT_TRUE(a.admitted());
  EXPECT_NE(a.explanations[0].find("= 10 Mb/s ≤ 10 Mb/s"), std::string::npos) << a.explanations[0];
  ASSERT_TRUE(r->admit("l", 0).ok());
  EXPECT_FALSE(r->can_admit("l2", 0).admitted()) << "the link is full";
}

TEST_F(ReadLaserTest, PublishesScansAtItsRateAndNothingWhenHalted) {
  auto r = test::compose(R"({"id": "r", "resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1},
                              "energy": {"capacity": 100}},
                              "actions": [{"name": "l", "action": "read_laser", "params": {"rate_hz": 5}}]})",
                         catalog, dir, Devices{&sensor, nullptr, nullptr});
  sensor.next.ranges = {1.0F, 2.0F};
  ASSERT_TRUE(r->activate("l", 0).ok());
  for (int i = 0; i <= 10; ++i) r->step(0.1 * i);  // 1 s at 10 Hz ticks
  EXPECT_EQ(sensor.reads, 6) << "5 Hz over [0, 1] s";
  auto s = r->latest("l", "scan");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->get<RangeData>()->ranges.size(), 2u);
  sensor.halted = true;
  const double stamp = s->stamp();
  for (int i = 11; i <= 20; ++i) r->step(0.1 * i);
  EXPECT_DOUBLE_EQ(r->latest("l", "scan")->stamp(), stamp) << "a halted sensor publishes nothing";
  EXPECT_EQ(*r->state("l"), ActionState::kActive);
}

}  // namespace
}  // namespace comutar
