// libFuzzer harness: every framework message, information type and ROS 2 device message as a
// peer puts it on the wire. The first byte picks the type; the rest is the serialized payload
// (CDR with its encapsulation header), decoded by the type support every endpoint uses
// (dds/wire_limits.hpp) and then by the codec (core/src/dds/*_codec.cpp) or the type's binding, as
// the data plane does with what a reader takes. The recipient filter reads the same bytes raw.
// Decoding refuses (false, nullopt) or yields a message; it never crashes, hangs or reads out of
// bounds. (It found that the generated decoders threw on a bad encapsulation: dds/hostile_test.cpp.)
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "dds/auction_codec.hpp"
#include "dds/framework_codec.hpp"
#include "dds/recipient_filter.hpp"
#include "dds/task_codec.hpp"
#include "dds/type_bindings.hpp"
#include "dds/wire_limits.hpp"

namespace {

// Deserializes `bytes` as Msg with the type support every endpoint uses (dds/wire_limits.hpp)
// and runs its codec's from_wire on what came out.
template <class Msg, class PubSub>
void decode(const std::uint8_t* bytes, std::size_t size) {
  static comutar::dds::NeverThrows<PubSub> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::copy(bytes, bytes + size, payload.data);
  payload.length = static_cast<std::uint32_t>(size);
  Msg m;
  if (!type.deserialize(&payload, &m)) return;
  (void)comutar::from_wire(m);
}

using Decoder = void (*)(const std::uint8_t*, std::size_t);
namespace msg = comutar::msg;
const Decoder kDecoders[] = {
    decode<msg::Announcement, msg::AnnouncementPubSubType>,
    decode<msg::BidReply, msg::BidReplyPubSubType>,
    decode<msg::Award, msg::AwardPubSubType>,
    decode<msg::StartReport, msg::StartReportPubSubType>,
    decode<msg::Withdrawal, msg::WithdrawalPubSubType>,
    decode<msg::ProducerRequest, msg::ProducerRequestPubSubType>,
    decode<msg::OfferReply, msg::OfferReplyPubSubType>,
    decode<msg::OfferRelease, msg::OfferReleasePubSubType>,
    decode<msg::ProgressReport, msg::ProgressReportPubSubType>,
    decode<msg::ProgressAck, msg::ProgressAckPubSubType>,
    decode<msg::QueryRequest, msg::QueryRequestPubSubType>,
    decode<msg::QueryAnswer, msg::QueryAnswerPubSubType>,
    decode<msg::DemandMessage, msg::DemandMessagePubSubType>,
    decode<msg::RobotAnnouncement, msg::RobotAnnouncementPubSubType>,
    decode<msg::TaskRequest, msg::TaskRequestPubSubType>,
    decode<msg::TaskReply, msg::TaskReplyPubSubType>,
    decode<msg::TaskStatus, msg::TaskStatusPubSubType>,
    decode<msg::DispatcherBeat, msg::DispatcherBeatPubSubType>,
    decode<msg::RobotState, msg::RobotStatePubSubType>,
};

// The information types actions exchange and the ROS 2 messages of a robot's devices, through
// their bindings (dds/type_bindings.hpp) as a reader of them decodes: type support, then from_dds.
constexpr const char* kBound[] = {"robot-pose", "range-data", "box-pose", "obstacles", "velocity-command",
                                  "ros2:nav_msgs/Odometry", "ros2:sensor_msgs/LaserScan", "ros2:geometry_msgs/Twist",
                                  "ros2:nav_msgs/OccupancyGrid"};

// Made once, before the first input (LLVMFuzzerInitialize): made on the way, libFuzzer would take
// them for what that input leaked.
std::vector<std::unique_ptr<eprosima::fastdds::dds::TopicDataType>> g_bound;

void decode_bound(std::size_t index, const std::uint8_t* bytes, std::size_t size) {
  eprosima::fastdds::dds::TopicDataType* type = g_bound[index].get();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::copy(bytes, bytes + size, payload.data);
  payload.length = static_cast<std::uint32_t>(size);
  void* sample = type->createData();
  if (type->deserialize(&payload, sample)) (void)comutar::dds::find_binding(kBound[index])->from_dds(sample);
  type->deleteData(sample);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (const char* name : kBound) g_bound.emplace_back(comutar::dds::bounded(comutar::dds::find_binding(name)->make_type()));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  constexpr std::size_t kTypes = sizeof(kDecoders) / sizeof(kDecoders[0]);
  constexpr std::size_t kBoundTypes = sizeof(kBound) / sizeof(kBound[0]);
  const std::size_t pick = data[0] % (kTypes + kBoundTypes);
  if (pick < kTypes) {
    kDecoders[pick](data + 1, size - 1);
  } else {
    decode_bound(pick - kTypes, data + 1, size - 1);
  }
  (void)comutar::dds::for_recipient(data + 1, static_cast<unsigned>(size - 1), "r1");
  return 0;
}
