// Names: the nearest known name for a typo, and ROS 2's rules for topic tokens.
#include "model/names.hpp"

#include <gtest/gtest.h>

namespace comutar {
namespace {

TEST(Names, NearestNameFindsATypoAndOnlyATypo) {
  const std::vector<std::string> loaded{"localize", "patrol", "read_laser", "transport"};
  EXPECT_EQ(nearest_name("patroll", loaded), "patrol");
  EXPECT_EQ(nearest_name("transprot", loaded), "transport");
  EXPECT_EQ(nearest_name("read-laser", loaded), "read_laser");
  EXPECT_EQ(nearest_name("teleport", loaded), std::nullopt) << "too far from every name";
  EXPECT_EQ(nearest_name("patrol", loaded), std::nullopt) << "the name itself is no suggestion";
  EXPECT_EQ(nearest_name("x", {}), std::nullopt);
}

TEST(Names, Ros2TokensFollowTheRos2Rules) {
  for (const char* ok : {"r1", "robot_1", "Guard", "_hidden", "a"}) {
    EXPECT_TRUE(check_ros2_token("robot id", ok).ok()) << ok;
  }
  auto dash = check_ros2_token("robot id", "robot-1");
  ASSERT_FALSE(dash.ok());
  EXPECT_EQ(dash.message(), "robot id 'robot-1': '-' is not allowed in a ROS 2 name (letters, digits, '_')");
  EXPECT_NE(check_ros2_token("robot id", "1robot").message().find("must not start with a digit"), std::string::npos);
  EXPECT_NE(check_ros2_token("robot id", "a__b").message().find("must not contain \"__\""), std::string::npos);
  EXPECT_EQ(check_ros2_token("robot id", "").message(), "robot id is empty");
  EXPECT_FALSE(check_ros2_token("port", "scan data").ok());
  EXPECT_FALSE(check_ros2_token("port", "scan/data").ok()) << "one token, no '/'";
}

}  // namespace
}  // namespace comutar
