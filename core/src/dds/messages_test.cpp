// The generated DDS type support (fastddsgen, at build time) round-trips samples through CDR
// and registers ROS 2 style type names; the auction's codec keeps every field of every role; the
// recipient filter reads their CDR.
#include <set>
#include <gtest/gtest.h>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "comutar/msg/AuctionPubSubTypes.h"
#include "comutar/msg/DispatchPubSubTypes.h"
#include "comutar/msg/RangeDataPubSubTypes.h"
#include "comutar/msg/RobotPosePubSubTypes.h"
#include "dds/auction_channels.hpp"
#include "dds/framework_codec.hpp"
#include "dds/recipient_filter.hpp"
#include "dds/task_codec.hpp"
#include "dds/wire_limits.hpp"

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

// The auction's messages survive the trip to the wire and back, each on its own type; the
// recipient filter reads the recipient off the CDR payload of every addressed type: what is for
// everyone or for the reader passes, what is for another robot does not, and what cannot be read
// passes (the filter never drops a sample it does not understand).
namespace {

using namespace comutar;

template <class Plain>
Plain through_cdr(const Plain& in) {
  using Wire = comutar::dds::Wire<Plain>;
  typename Wire::PubSub type;
  typename Wire::Msg m = to_wire(in);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  typename Wire::Msg out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return from_wire(out);
}

template <class Plain>
eprosima::fastrtps::rtps::SerializedPayload_t payload_of(const Plain& in) {
  typename comutar::dds::Wire<Plain>::PubSub type;
  auto m = to_wire(in);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  return payload;
}

TEST(AuctionWire, EveryRoleHasItsOwnRos2StyleTypeAndTopic) {
  EXPECT_STREQ(msg::AnnouncementPubSubType().getName(), "comutar::msg::dds_::Announcement_");
  EXPECT_STREQ(msg::BidReplyPubSubType().getName(), "comutar::msg::dds_::BidReply_");
  EXPECT_STREQ(msg::ProgressReportPubSubType().getName(), "comutar::msg::dds_::ProgressReport_");
  EXPECT_STREQ(topic_name(AuctionTopic::kAward), "rt/comutar/auction/award");
  EXPECT_STREQ(topic_name(topic_of(AuctionMessage(OfferMessage{}))), "rt/comutar/coalition/offer");
}

TEST(AuctionWire, AnnouncementsBidsAndAwardsRoundTrip) {
  AnnounceMessage a{"auc/3", "auc", RoundKind::kJoint, 1.5, {"r9"}, {{"t1", "transport", R"({"x":1})"}, {"t2", "survey", "{}"}}};
  AnnounceMessage a2 = through_cdr(a);
  EXPECT_EQ(a2.auction_id, "auc/3");
  EXPECT_EQ(a2.round, RoundKind::kJoint);
  EXPECT_DOUBLE_EQ(a2.deadline, 1.5);
  EXPECT_EQ(a2.excluded, std::vector<std::string>{"r9"});
  ASSERT_EQ(a2.tasks.size(), 2u);
  EXPECT_EQ(a2.tasks[1].task_kind, "survey");
  EXPECT_EQ(a2.tasks[0].params_json, R"({"x":1})");

  BidsMessage b{"auc", "r1", "auc/3", RoundKind::kJoint, {}};
  b.answers.push_back({"t1", BidsMessage::Answer::kBid, "transport", 4.25, {"r1/transport", "r2/localize"}, false, ""});
  b.answers.push_back({"t2", BidsMessage::Answer::kRefusal, "", 0.0, {}, true, "no survey action"});
  BidsMessage b2 = through_cdr(b);
  EXPECT_EQ(b2.recipient, "auc");
  EXPECT_EQ(b2.bidder, "r1");
  ASSERT_EQ(b2.answers.size(), 2u);
  EXPECT_EQ(b2.answers[0].answer, BidsMessage::Answer::kBid);
  EXPECT_DOUBLE_EQ(b2.answers[0].cost, 4.25);
  EXPECT_FALSE(b2.answers[0].held);
  EXPECT_EQ(b2.answers[0].members.size(), 2u);
  EXPECT_EQ(b2.answers[1].answer, BidsMessage::Answer::kRefusal);
  EXPECT_EQ(b2.answers[1].reason, "no survey action");

  AwardMessage w{"auc/3", "auc", RoundKind::kSingleTask, {{"t1", "r1", "transport", 4.25, {"r1/transport"}, true}}, 2.5};
  AwardMessage w2 = through_cdr(w);
  EXPECT_EQ(w2.round, RoundKind::kSingleTask);
  EXPECT_EQ(w2.holder_lease, 2.5);
  ASSERT_EQ(w2.awards.size(), 1u);
  EXPECT_EQ(w2.awards[0].bidder, "r1");
  EXPECT_EQ(w2.awards[0].members, std::vector<std::string>{"r1/transport"});

  StartedMessage s{"auc", "r1", "auc/3", RoundKind::kJoint, {{"t1", {"r1/laser (no device)"}}}};
  StartedMessage s2 = through_cdr(s);
  EXPECT_EQ(s2.robot, "r1");
  ASSERT_EQ(s2.tasks.size(), 1u);
  EXPECT_EQ(s2.tasks[0].failed, std::vector<std::string>{"r1/laser (no device)"});
  EXPECT_EQ(through_cdr(WithdrawMessage{"t1", "auc", ""}).task_id, "t1");
  EXPECT_EQ(through_cdr(WithdrawMessage{"t1", "auc", "auc/7"}).auction_id, "auc/7");
}

TEST(AuctionWire, CoalitionMessagesAndProgressRoundTrip) {
  RequestMessage r{"r1/q4", "r1", "auc/3", "t1", 2, 0.25, "robot-pose", "transport"};
  RequestMessage r2 = through_cdr(r);
  EXPECT_EQ(r2.request_id, "r1/q4");
  EXPECT_EQ(r2.depth, 2);
  EXPECT_DOUBLE_EQ(r2.deadline, 0.25);
  EXPECT_EQ(r2.from_action, "transport");

  OfferMessage o;
  o.recipient = "r1";
  o.producer = "r2";
  o.request_id = "r1/q4";
  o.offered = true;
  o.instance = "localize";
  o.port = "pose";
  o.topic = "rt/r2/localize/pose";
  o.cost = 0.5;
  OfferMessage o2 = through_cdr(o);
  EXPECT_TRUE(o2.offered);
  EXPECT_EQ(o2.topic, "rt/r2/localize/pose");
  o.offered = false;
  o.reason = "busy";
  EXPECT_FALSE(through_cdr(o).offered);

  ReleaseMessage rel{"r2", "r1", "t1", "localize"};
  EXPECT_EQ(through_cdr(rel).instance, "localize");

  ProgressMessage p{"r1", 41, "t1", "auc/3", "transport", 0.75, R"({"goal_x":2})", {}, {"transport", "localize"}, {30, 4, 6, 2, 18},
                    {3, "no admissible motion", 4.5, "no admissible motion (30 of 30 candidates blocked)"}};
  ProgressMessage p2 = through_cdr(p);
  EXPECT_EQ(p2.motion.stalls, 3u);
  EXPECT_EQ(p2.motion.stopped, "no admissible motion");
  EXPECT_DOUBLE_EQ(p2.motion.still_for, 4.5);
  EXPECT_EQ(p2.motion.still_because, p.motion.still_because);
  EXPECT_DOUBLE_EQ(p2.progress, 0.75);
  EXPECT_EQ(p2.active.size(), 2u);
  EXPECT_EQ(p2.window.sampled, 30u);
  EXPECT_EQ(p2.window.admissible, 18u);
  EXPECT_EQ(p2.seq, 41u);

  ProgressAckMessage ack{"r1", "dispatcher", "t1", "auc/3", 41, 2.0};
  ProgressAckMessage ack2 = through_cdr(ack);
  EXPECT_EQ(ack2.recipient, "r1");
  EXPECT_EQ(ack2.auctioneer, "dispatcher");
  EXPECT_EQ(ack2.auction_id, "auc/3");
  EXPECT_EQ(ack2.seq, 41u);
  EXPECT_DOUBLE_EQ(ack2.lease, 2.0);
}

TEST(AuctionWire, AnEnumValueOffItsSetReadsAsTheSafeSide) {
  msg::BidReply bids;
  msg::TaskAnswer answer;
  answer.task_id("t1");
  answer.answer(static_cast<msg::AnswerKind>(7));
  answer.cost(0.0);
  bids.answers().push_back(answer);
  bids.round(static_cast<msg::RoundKind>(9));
  BidsMessage b = from_wire(bids);
  EXPECT_EQ(b.answers.at(0).answer, BidsMessage::Answer::kRefusal) << "not a bid, so it cannot win";
  EXPECT_EQ(b.round, RoundKind::kSingleTask);
  msg::OfferReply offer;
  offer.answer(static_cast<msg::OfferKind>(5));
  EXPECT_FALSE(from_wire(offer).offered) << "not an offer, so nothing is taken from the producer";
}

TEST(DemandWire, EveryKindRoundTripsAndAKindOffTheSetIsDropped) {
  for (DemandKind k : {DemandKind::kCheck, DemandKind::kReserve, DemandKind::kReply, DemandKind::kUpdate,
                       DemandKind::kRelease, DemandKind::kRevoke}) {
    DemandMessage d;
    d.kind = k;
    d.owner = "r2";
    d.demands.push_back({"r1/relay", "bandwidth", "bandwidth", 12.5});
    auto wire = to_wire(d);
    ASSERT_TRUE(wire.ok());
    auto back = from_wire(*wire);
    ASSERT_TRUE(back.has_value()) << to_string(k);
    EXPECT_EQ(back->kind, k);
    EXPECT_DOUBLE_EQ(std::get<double>(back->demands.at(0).value), 12.5);
  }
  msg::DemandMessage unknown;
  unknown.kind(static_cast<msg::DemandKind>(99));
  EXPECT_FALSE(from_wire(unknown).has_value()) << "a kind no robot knows is not handled as one it knows";
}

// A robot's state keeps its actions, scalar and region loads and the demands behind them through
// the codec and CDR; a plugin-defined load travels as its description only.
TEST(RobotStateWire, LoadsRegionsAndHoldsRoundTripAndACustomLoadIsItsTextOnly) {
  RobotStateMessage s;
  s.robot_id = "r1";
  s.mission_time = 12.5;
  s.actions = {{"transport", "active", {{"pose", "r2/localize/pose"}}}, {"survey", "failed", {}}};
  Region stay = Region::box(-3, 3, -2, 2);
  stay.keep_out({1, 1, 0.5});
  s.resources.push_back({"bandwidth", "bandwidth", 100.0, 42.0, "42 Mb/s", {{"r1/relay", "bandwidth", "bandwidth", 30.0},
                                                                            {"r2/relay", "bandwidth", "bandwidth", 12.0}}});
  s.resources.push_back({"position", "position", std::nullopt, stay, "box", {{"r1/transport", "position", "position", stay}}});
  s.resources.push_back({"tokens", "tokens", std::nullopt, std::nullopt, "two tokens", {}});
  s.sampled = 225;
  s.admissible = 180;
  s.stopped_because = "told to";
  s.footprint_radius = 0.25;
  msg::RobotState wire = to_wire(s);
  msg::RobotStatePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&wire)());
  ASSERT_TRUE(type.serialize(&wire, &payload));
  msg::RobotState decoded;
  ASSERT_TRUE(type.deserialize(&payload, &decoded));
  const RobotStateMessage back = from_wire(decoded);
  EXPECT_EQ(back.robot_id, "r1");
  EXPECT_DOUBLE_EQ(back.mission_time, 12.5);
  ASSERT_EQ(back.actions.size(), 2u);
  EXPECT_EQ(back.actions[1].state, "failed");
  ASSERT_EQ(back.actions[0].inputs.size(), 1u);
  EXPECT_EQ(back.actions[0].inputs[0].source, "r2/localize/pose");
  ASSERT_EQ(back.resources.size(), 3u);
  EXPECT_DOUBLE_EQ(*back.resources[0].capacity, 100.0);
  EXPECT_DOUBLE_EQ(std::get<double>(*back.resources[0].load), 42.0);
  ASSERT_EQ(back.resources[0].holds.size(), 2u);
  EXPECT_EQ(back.resources[0].holds[1].holder, "r2/relay");
  EXPECT_FALSE(back.resources[1].capacity.has_value());
  const Region& region = std::get<Region>(*back.resources[1].load);
  EXPECT_TRUE(region.contains(-2, -1));
  EXPECT_FALSE(region.contains(1, 1)) << "the keep-out disc came through";
  EXPECT_FALSE(region.contains(3.5, 0));
  EXPECT_FALSE(back.resources[2].load.has_value());
  EXPECT_EQ(back.resources[2].text, "two tokens");
  EXPECT_EQ(back.sampled, 225u);
  EXPECT_EQ(back.admissible, 180u);
  EXPECT_EQ(back.stopped_because, "told to");
  EXPECT_DOUBLE_EQ(back.footprint_radius, 0.25);
}

// A task table entry keeps every field through the codec and CDR (a standby takes over from
// it: round and cost re-attach the coalition, gave_up keeps who may not bid again), and a state
// off the service's set is refused rather than sent.
TEST(TaskWire, ATaskTableEntryRoundTripsAndAStateOffTheSetIsRefused) {
  comutar::TaskStatusMessage in;
  in.task_id = "t1";
  in.kind = "transport";
  in.params_json = R"({"trips":1})";
  in.at = 2.5;
  in.submitted = 2.0;
  in.state = "running";
  in.lead = "r1/transport";
  in.coalition = {"r1/localize", "r1/transport"};
  in.round = "dispatcher/b2.7";
  in.cost = 4.25;
  in.progress = 0.4;
  in.allocations = 2;
  in.gave_up = {"r2"};
  in.reason = "r2 made no progress for 20.0 s";
  in.dispatcher = "alpha";
  in.updated = 9.0;
  in.history = {{2.0, "submitted", "pending", "transport"}, {9.0, "allocated", "running", "r1/localize r1/transport"}};
  auto wire = comutar::to_wire(in);
  ASSERT_TRUE(wire.has_value());
  comutar::msg::TaskStatusPubSubType type;
  EXPECT_STREQ(type.getName(), "comutar::msg::dds_::TaskStatus_");
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&*wire)());
  ASSERT_TRUE(type.serialize(&*wire, &payload));
  comutar::msg::TaskStatus back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  auto out = comutar::from_wire(back);
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(out->task_id, "t1");
  EXPECT_EQ(out->state, "running");
  EXPECT_EQ(out->coalition, in.coalition);
  EXPECT_EQ(out->round, "dispatcher/b2.7");
  EXPECT_DOUBLE_EQ(out->cost, 4.25);
  EXPECT_EQ(out->gave_up, std::vector<std::string>{"r2"});
  EXPECT_EQ(out->allocations, 2u);
  ASSERT_EQ(out->history.size(), 2u);
  EXPECT_EQ(out->history[1].what, "allocated");
  EXPECT_EQ(out->history[1].state, "running");
  EXPECT_DOUBLE_EQ(out->submitted, 2.0);
  in.state = "paused";
  EXPECT_FALSE(comutar::to_wire(in).has_value());
}

// A table entry is bounded by its wire limit: the oldest steps go first, the newest stay.
TEST(TaskWire, ATaskTableEntryPastItsWireLimitKeepsItsNewestSteps) {
  comutar::TaskStatusMessage in;
  in.task_id = "t1";
  in.kind = "transport";
  in.params_json = "{}";
  in.state = "running";
  for (int i = 0; i < 200; ++i) in.history.push_back({1.0 * i, "progress", "running", std::string(500, 'd')});
  in.history.back().what = "newest";
  auto wire = comutar::to_wire(in);
  ASSERT_TRUE(wire.has_value());
  const std::uint32_t limit = comutar::dds::wire_limit("comutar::msg::dds_::TaskStatus_");
  EXPECT_LE(comutar::msg::TaskStatus::getCdrSerializedSize(*wire), limit);
  EXPECT_GT(wire->history().size(), 10u);
  EXPECT_LT(wire->history().size(), 200u);
  EXPECT_EQ(wire->history().back().what(), "newest");
  EXPECT_EQ(comutar::dds::wire_limit("no::such::Type_"), comutar::dds::kDefaultWireLimit);
}

TEST(RecipientFilter, PassesWhatIsForEveryoneOrForTheReaderOnly) {
  for (std::size_t entries : {0u, 12u}) {
    BidsMessage b{"auctioneer", "r3", "auctioneer/7", RoundKind::kJoint, {}};
    for (std::size_t i = 0; i < entries; ++i) {
      b.answers.push_back({"t" + std::to_string(i), BidsMessage::Answer::kBid, "transport", 1.0, {"r3/transport"}, true, ""});
    }
    auto for_auctioneer = payload_of(b);
    EXPECT_TRUE(comutar::dds::for_recipient(for_auctioneer.data, for_auctioneer.length, "auctioneer"));
    EXPECT_FALSE(comutar::dds::for_recipient(for_auctioneer.data, for_auctioneer.length, "r1"));
    b.recipient.clear();
    auto broadcast = payload_of(b);
    EXPECT_TRUE(comutar::dds::for_recipient(broadcast.data, broadcast.length, "r1"));
  }
}

// A hosting participant's filter names a set: written as a MATCH pattern (so DDS tools show
// what it does), read back as the names, never run as a regular expression.
TEST(RecipientFilter, AHostedSetIsWrittenAsAPatternAndReadBackAsItsNames) {
  using comutar::dds::recipients_of_pattern;
  using comutar::dds::recipients_pattern;
  EXPECT_EQ(recipients_pattern({"r1", "r_2"}), "'^(r1|r_2)$'");
  EXPECT_EQ(recipients_of_pattern(recipients_pattern({"r1", "r_2"})), (std::set<std::string>{"r1", "r_2"}));
  EXPECT_EQ(recipients_of_pattern(recipients_pattern({})), std::set<std::string>{}) << "none: only what is for everyone";
  // Names with other characters are escaped, and read back whole.
  EXPECT_EQ(recipients_pattern({"a.b|c"}), "'^(a\\.b\\|c)$'");
  EXPECT_EQ(recipients_of_pattern(recipients_pattern({"a.b|c", "d"})), (std::set<std::string>{"a.b|c", "d"}));
  EXPECT_FALSE(recipients_of_pattern("'r1'").has_value()) << "not a pattern of this filter";
  EXPECT_FALSE(recipients_of_pattern("^(r1").has_value());
  OfferMessage o;
  o.recipient = "r2";
  auto offer = payload_of(o);
  EXPECT_TRUE(comutar::dds::for_recipients(offer.data, offer.length, {"r1", "r2"}));
  EXPECT_FALSE(comutar::dds::for_recipients(offer.data, offer.length, {"r1", "r3"}));
  EXPECT_FALSE(comutar::dds::for_recipients(offer.data, offer.length, {}));
  o.recipient.clear();
  auto broadcast = payload_of(o);
  EXPECT_TRUE(comutar::dds::for_recipients(broadcast.data, broadcast.length, {}));
}

TEST(RecipientFilter, ReadsEveryAddressedType) {
  auto started = payload_of(StartedMessage{"auc", "r1", "auc/1", RoundKind::kSingleTask, {{"t", {}}}});
  OfferMessage o;
  o.recipient = "r2";
  o.producer = "r1";
  auto offer = payload_of(o);
  auto release = payload_of(ReleaseMessage{"r3", "r1", "t", "localize"});
  EXPECT_TRUE(comutar::dds::for_recipient(started.data, started.length, "auc"));
  EXPECT_FALSE(comutar::dds::for_recipient(started.data, started.length, "r1"));
  EXPECT_TRUE(comutar::dds::for_recipient(offer.data, offer.length, "r2"));
  EXPECT_FALSE(comutar::dds::for_recipient(offer.data, offer.length, "r1"));
  EXPECT_TRUE(comutar::dds::for_recipient(release.data, release.length, "r3"));
  EXPECT_FALSE(comutar::dds::for_recipient(release.data, release.length, "r1"));
  static_assert(kAddressed<BidsMessage> && kAddressed<OfferMessage> && !kAddressed<AnnounceMessage> &&
                !kAddressed<AwardMessage> && !kAddressed<ProgressMessage>);
}

TEST(RecipientFilter, ASampleItCannotReadPasses) {
  auto p = payload_of(BidsMessage{"auctioneer", "r3", "a/1", RoundKind::kSingleTask, {}});
  EXPECT_TRUE(comutar::dds::for_recipient(p.data, 10, "r1")) << "truncated inside the recipient";
  std::vector<unsigned char> garbage{0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0x7f};
  EXPECT_TRUE(comutar::dds::for_recipient(garbage.data(), static_cast<unsigned>(garbage.size()), "r1"))
      << "a string length past the end";
  EXPECT_TRUE(comutar::dds::for_recipient(nullptr, 0, "r1"));
}

}  // namespace
