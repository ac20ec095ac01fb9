// The generated DDS type support (fastddsgen, at build time) round-trips samples through CDR
// and registers ROS 2 style type names.
#include <gtest/gtest.h>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "comutar/msg/RangeDataPubSubTypes.h"
#include "comutar/msg/RobotPosePubSubTypes.h"

namespace {

TEST(GeneratedTypes, RobotPoseRoundTripsThroughCdr) {
  comutar::msg::RobotPosePubSubType type;
  EXPECT_STREQ(type.getName(), "comutar::msg::dds_::RobotPose_");
  comutar::msg::RobotPose in;
  in.robot_id("r1");
  in.frame_id("map");
  in.x(1.5);
  in.y(-2.0);
  in.theta(0.25);
  in.covariance()[0] = 0.01;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
  ASSERT_TRUE(type.serialize(&in, &payload));
  comutar::msg::RobotPose out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out.robot_id(), "r1");
  EXPECT_DOUBLE_EQ(out.x(), 1.5);
  EXPECT_DOUBLE_EQ(out.theta(), 0.25);
  EXPECT_DOUBLE_EQ(out.covariance()[0], 0.01);
}

TEST(GeneratedTypes, RangeDataCarriesItsScan) {
  comutar::msg::RangeDataPubSubType type;
  EXPECT_STREQ(type.getName(), "comutar::msg::dds_::RangeData_");
  comutar::msg::RangeData in;
  in.ranges({1.0F, 2.0F, 3.5F});
  in.range_max(8.0F);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
  ASSERT_TRUE(type.serialize(&in, &payload));
  comutar::msg::RangeData out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  ASSERT_EQ(out.ranges().size(), 3u);
  EXPECT_FLOAT_EQ(out.ranges()[2], 3.5F);
}

}  // namespace
