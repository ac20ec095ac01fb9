// libFuzzer harness: every framework message as a peer puts it on the wire. The first byte picks
// the type; the rest is the serialized payload (CDR with its encapsulation header), decoded by the
// generated type support and then by the codec (core/src/dds/*_codec.cpp), as the data plane does
// with what a reader takes. The recipient filter reads the same bytes raw. Decoding refuses
// (false, nullopt) or yields a message; it never crashes, hangs or reads out of bounds.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "dds/auction_codec.hpp"
#include "dds/framework_codec.hpp"
#include "dds/recipient_filter.hpp"
#include "dds/task_codec.hpp"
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
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  constexpr std::size_t kTypes = sizeof(kDecoders) / sizeof(kDecoders[0]);
  kDecoders[data[0] % kTypes](data + 1, size - 1);
  (void)comutar::dds::for_recipient(data + 1, static_cast<unsigned>(size - 1), "r1");
  return 0;
}
