// A hostile participant that writes raw bytes under a framework type's name, as any DDS program
// on the domain can. Found by test/fuzz/fuzz_messages: a sample with a bad encapsulation header
// threw out of the generated decoder, through Fast DDS's take(), and ended the process. The
// reader must drop it and go on reading.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/rtps/common/SerializedPayload.h>

#include "comutar/msg/AuctionPubSubTypes.h"
#include "dataplane/data_plane.hpp"
#include "dds/auction_channels.hpp"
#include "dds/auction_codec.hpp"

namespace comutar {
namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;
constexpr int kDomain = 88;  // no other test uses it

// Writes whatever bytes it is given, under the name of the framework's announcement type.
class RawBytes final : public fdds::TopicDataType {
 public:
  RawBytes() {
    setName("comutar::msg::dds_::Announcement_");
    m_typeSize = 4096;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto* bytes = static_cast<std::vector<unsigned char>*>(data);
    std::memcpy(payload->data, bytes->data(), bytes->size());
    payload->length = static_cast<std::uint32_t>(bytes->size());
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<std::uint32_t>(static_cast<std::vector<unsigned char>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<unsigned char>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<unsigned char>*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

std::vector<unsigned char> announcement_bytes(const std::string& auction) {
  AnnounceMessage a;
  a.auction_id = auction;
  a.auctioneer = "evil";
  a.deadline = 0.5;
  a.tasks.push_back({"t1", "transport", "{}"});
  msg::Announcement m = to_wire(a);
  msg::AnnouncementPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  return {payload.data, payload.data + payload.length};
}

TEST(HostilePeer, ASampleThatCannotBeDecodedIsDroppedAndTheReaderGoesOn) {
  InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions o;
  o.domain_id = kDomain;
  o.participant_name = "r1";
  auto plane = DataPlane::create(o, types);
  ASSERT_TRUE(plane.ok()) << plane.error().message();
  std::atomic<int> heard{0};
  (*plane)->on_auction([&](const AuctionMessage& m) {
    if (std::holds_alternative<AnnounceMessage>(m)) ++heard;
  });

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* p = factory->create_participant(kDomain, fdds::PARTICIPANT_QOS_DEFAULT);
  ASSERT_NE(p, nullptr);
  fdds::TypeSupport raw(new RawBytes());
  ASSERT_EQ(raw.register_type(p), ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic = p->create_topic(kAuctionTopicNames[0], raw.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.history().depth = 10;
  fdds::DataWriter* w = pub->create_datawriter(topic, wq);
  ASSERT_NE(w, nullptr);
  fdds::PublicationMatchedStatus matched;
  for (int i = 0; i < 100 && (w->get_publication_matched_status(matched), matched.current_count) == 0; ++i) {
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_GT(matched.current_count, 0) << "the robot's reader never matched";

  // PL_CDR_LE: an encapsulation the generated decoder throws on; then a truncated one; then junk.
  std::vector<unsigned char> bad_encapsulation{0x00, 0x03, 0x00, 0x00, 0x72, 0x00, 0x00, 0x00};
  std::vector<unsigned char> truncated = announcement_bytes("evil/1");
  truncated.resize(truncated.size() / 2);
  std::vector<unsigned char> junk(64, 0xff);
  for (auto* bytes : {&bad_encapsulation, &truncated, &junk}) ASSERT_TRUE(w->write(bytes));
  std::vector<unsigned char> good = announcement_bytes("evil/2");
  ASSERT_TRUE(w->write(&good));
  for (int i = 0; i < 100 && heard.load() == 0; ++i) std::this_thread::sleep_for(50ms);
  EXPECT_EQ(heard.load(), 1) << "the one well-formed announcement after the bad ones is delivered, and only it";

  p->delete_contained_entities();
  factory->delete_participant(p);
}

}  // namespace
}  // namespace comutar
