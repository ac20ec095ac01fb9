// The generated DDS type support (fastddsgen, at build time) round-trips samples through CDR
// and registers ROS 2 style type names; the auction topic's recipient filter reads their CDR.
#include <gtest/gtest.h>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "comutar/msg/FrameworkPubSubTypes.h"
#include "comutar/msg/RangeDataPubSubTypes.h"
#include "comutar/msg/RobotPosePubSubTypes.h"
#include "dds/recipient_filter.hpp"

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

// The auction topic's recipient filter reads the recipient off the CDR payload: what is for
// everyone or for the reader passes, what is for another robot does not, and what cannot be read
// passes (the filter never drops a sample it does not understand).
namespace {

eprosima::fastrtps::rtps::SerializedPayload_t auction_payload(const std::string& recipient, std::size_t entries) {
  comutar::msg::AuctionMessagePubSubType type;
  comutar::msg::AuctionMessage m;
  m.kind("answers");
  m.auction_id("auctioneer/7");
  m.sender("r3");
  m.recipient(recipient);
  for (std::size_t i = 0; i < entries; ++i) {
    comutar::msg::RoundEntry e;
    e.task_id("t" + std::to_string(i));
    e.members({"r3/transport", "r3/localize"});
    m.entries().push_back(e);
  }
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  return payload;
}

TEST(RecipientFilter, PassesWhatIsForEveryoneOrForTheReaderOnly) {
  for (std::size_t entries : {0u, 12u}) {
    auto for_auctioneer = auction_payload("auctioneer", entries);
    EXPECT_TRUE(comutar::dds::for_recipient(for_auctioneer.data, for_auctioneer.length, "auctioneer"));
    EXPECT_FALSE(comutar::dds::for_recipient(for_auctioneer.data, for_auctioneer.length, "r1"));
    auto broadcast = auction_payload("", entries);
    EXPECT_TRUE(comutar::dds::for_recipient(broadcast.data, broadcast.length, "r1"));
  }
}

TEST(RecipientFilter, ASampleItCannotReadPasses) {
  auto p = auction_payload("auctioneer", 0);
  EXPECT_TRUE(comutar::dds::for_recipient(p.data, 10, "r1")) << "truncated before the recipient";
  std::vector<unsigned char> garbage{0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0x7f};
  EXPECT_TRUE(comutar::dds::for_recipient(garbage.data(), static_cast<unsigned>(garbage.size()), "r1"))
      << "a string length past the end";
  EXPECT_TRUE(comutar::dds::for_recipient(nullptr, 0, "r1"));
}

}  // namespace
