// A reply waits for its recipient's reader. Discovery matches each direction on its own: CI saw
// an auctioneer that had matched a robot's bid writer (its reader knew the writer) announce, the
// robot bid at once, and the bid was lost, because the robot's writer did not know the
// auctioneer's reader yet (VOLATILE: a sample with no reader matched is gone). Played here by
// an auctioneer that creates its bid reader only after the robot heard the announcement.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "comutar/msg/AuctionPubSubTypes.h"
#include "dataplane/data_plane.hpp"
#include "dds/auction_channels.hpp"
#include "dds/auction_codec.hpp"
#include "dds/wire_limits.hpp"

namespace comutar {
namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

// An auctioneer as a bare participant: its announcement writer now, its bid reader when asked.
class SlowAuctioneer {
 public:
  explicit SlowAuctioneer(int domain) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
    announce_type_ = fdds::TypeSupport(dds::wire_type<msg::AnnouncementPubSubType>());
    bids_type_ = fdds::TypeSupport(dds::wire_type<msg::BidReplyPubSubType>());
    announce_type_.register_type(participant_);
    bids_type_.register_type(participant_);
    auto* topic = participant_->create_topic(kAuctionTopicNames[0], announce_type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Publisher* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    writer_ = pub->create_datawriter(topic, wq);
  }
  ~SlowAuctioneer() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  bool matched() const {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count > 0;
  }
  bool announce() {
    AnnounceMessage a;
    a.auction_id = "slow/1";
    a.auctioneer = "slow";
    a.deadline = 3.0;
    a.tasks.push_back({"t1", "transport", "{}"});
    msg::Announcement m = to_wire(a);
    return writer_->write(&m);
  }
  void open_bids() {
    auto* topic = participant_->create_topic(kAuctionTopicNames[1], bids_type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Subscriber* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos rq = sub->get_default_datareader_qos();
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    bids_ = sub->create_datareader(topic, rq);
  }
  // Bids taken within `seconds`.
  int bids(std::chrono::milliseconds within) {
    int n = 0;
    for (auto until = std::chrono::steady_clock::now() + within; std::chrono::steady_clock::now() < until;) {
      msg::BidReply m;
      fdds::SampleInfo info;
      while (bids_->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) n += info.valid_data ? 1 : 0;
      std::this_thread::sleep_for(20ms);
    }
    return n;
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::TypeSupport announce_type_, bids_type_;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* bids_ = nullptr;
};

struct Robot {
  explicit Robot(int domain) {
    DataPlaneOptions o;
    o.domain_id = domain;
    o.participant_name = "r1";
    auto p = DataPlane::create(o, types);
    EXPECT_TRUE(p.ok()) << p.error().message();
    plane = std::move(*p);
    // Bids at once, as a robot's market does, from a thread of its own.
    plane->on_auction([this](const AuctionMessage& m) {
      const auto* a = std::get_if<AnnounceMessage>(&m);
      if (a == nullptr) return;
      heard = true;
      BidsMessage b{a->auctioneer, "r1", a->auction_id, RoundKind::kSingleTask, {}};
      b.answers.push_back({a->tasks.at(0).task_id, BidsMessage::Answer::kBid, "p0", 1.0, {"r1/p0"}, true, ""});
      std::thread([this, b] {
        sent = plane->send_auction(b).ok();
        done = true;
      }).detach();
    });
  }
  ~Robot() {
    for (int i = 0; i < 300 && !done; ++i) std::this_thread::sleep_for(10ms);
    plane->on_auction({});
  }
  InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  std::unique_ptr<DataPlane> plane;
  std::atomic<bool> heard{false}, sent{false}, done{false};
};

// Domains 82 and 83: no other test uses them.
TEST(ReplyPath, ABidWaitsForTheAuctioneersReaderThatIsNotMatchedYet) {
  Robot robot(83);
  SlowAuctioneer slow(83);
  for (int i = 0; i < 100 && !slow.matched(); ++i) std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(slow.matched()) << "the robot's announcement reader never matched";
  ASSERT_TRUE(slow.announce());
  for (int i = 0; i < 100 && !robot.heard; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(robot.heard);
  std::this_thread::sleep_for(200ms);  // the robot bids now, before the bid reader exists
  EXPECT_FALSE(robot.done) << "the bid was written with nobody to read it";
  slow.open_bids();
  EXPECT_EQ(slow.bids(2000ms), 1) << "the bid arrives once the auctioneer's reader is matched";
  EXPECT_TRUE(robot.sent);
}

TEST(ReplyPath, AReplyToAReaderThatNeverComesIsSentAfterABoundedWait) {
  Robot robot(82);
  SlowAuctioneer slow(82);
  for (int i = 0; i < 100 && !slow.matched(); ++i) std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(slow.matched());
  ASSERT_TRUE(slow.announce());
  for (int i = 0; i < 100 && !robot.heard; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(robot.heard);
  for (int i = 0; i < 300 && !robot.done; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(robot.done) << "the send returned: an auctioneer without a bid reader does not hold the robot";
  EXPECT_TRUE(robot.sent);
}

}  // namespace
}  // namespace comutar
