// relay_data, loaded from its .so: coordination as constraints on the gateway robot (Fig. 5).
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace comutar {
namespace {

class RelayDataTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(loader.load(COMUTAR_PLUGIN_FILE).ok()); }
  Catalog catalog;
  PluginLoader loader{catalog};
  test::Directory dir;
};

TEST_F(RelayDataTest, ReservesTheGatewaysBandwidthAndPosition) {
  auto gw = test::compose(R"({"id": "gw", "resources": {"bandwidth": {"capacity": 20}, "position": {}}})", catalog, dir);
  auto src = test::compose(R"({"id": "src", "resources": {"bandwidth": {"capacity": 100}},
    "actions": [{"name": "a", "action": "relay_data", "params": {"gateway": "gw", "rate_hz": 100, "sample_kbit": 150}},
                {"name": "b", "action": "relay_data", "params": {"gateway": "gw", "rate_hz": 100, "sample_kbit": 60,
                                                                 "base_x": 100, "link_range": 5}}]})",
                           catalog, dir);
  ASSERT_TRUE(src->admit("a", 0).ok());  // 15 Mb/s on both links
  Admission b = src->can_admit("b", 0);
  ASSERT_FALSE(b.admitted());
  // 15 + 6 > 20 on the gateway, and the two relays want the gateway in disjoint places.
  EXPECT_EQ(b.refusals.size(), 2u);
  EXPECT_NE(b.refusals[0].find("bandwidth@gw"), std::string::npos) << b.refusals[0];
  EXPECT_NE(b.refusals[1].find("position@gw"), std::string::npos) << b.refusals[1];
}

TEST_F(RelayDataTest, NeedsAGatewayOtherThanItself) {
  auto bad = Robot::compose(test::robot_manifest(R"({"id": "r", "resources": {"bandwidth": {"capacity": 1}},
    "actions": [{"name": "a", "action": "relay_data"}, {"name": "b", "action": "relay_data", "params": {"gateway": "r"}}]})"),
                            catalog, dir);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("must name a robot"), std::string::npos) << bad.error().message();
  EXPECT_NE(bad.error().message().find("its own gateway"), std::string::npos) << bad.error().message();
}

}  // namespace
}  // namespace comutar
