// The auction's topics, one Channel per message role (dataplane/auction_messages.hpp ↔
// idl/comutar/msg/Auction.idl). The readers of the addressed topics (bids, start reports, offers, releases)
// filter for the participant's recipient id when it has one.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <variant>

#include "dataplane/auction_messages.hpp"
#include "dds/auction_codec.hpp"
#include "dds/channel.hpp"

namespace comutar::dds {

// Each plain message's generated type and its type support.
template <class Plain>
struct Wire;
#define COMUTAR_AUCTION_WIRE(Plain, Type)     \
  template <>                                 \
  struct Wire<Plain> {                        \
    using Msg = msg::Type;                    \
    using PubSub = msg::Type##PubSubType;     \
  };
COMUTAR_AUCTION_WIRE(AnnounceMessage, Announcement)
COMUTAR_AUCTION_WIRE(BidsMessage, BidReply)
COMUTAR_AUCTION_WIRE(AwardMessage, Award)
COMUTAR_AUCTION_WIRE(StartedMessage, StartReport)
COMUTAR_AUCTION_WIRE(WithdrawMessage, Withdrawal)
COMUTAR_AUCTION_WIRE(RequestMessage, ProducerRequest)
COMUTAR_AUCTION_WIRE(OfferMessage, OfferReply)
COMUTAR_AUCTION_WIRE(ReleaseMessage, OfferRelease)
COMUTAR_AUCTION_WIRE(ProgressMessage, ProgressReport)
COMUTAR_AUCTION_WIRE(ProgressAckMessage, ProgressAck)
#undef COMUTAR_AUCTION_WIRE

template <class Plain>
using ChannelFor = Channel<typename Wire<Plain>::Msg, typename Wire<Plain>::PubSub>;

class AuctionChannels {
 public:
  // KEEP_LAST depth of every auction topic: a joint round's burst of answers fits.
  static constexpr int32_t kDepth = 5000;

  bool start(fdds::DomainParticipant* participant, fdds::Publisher* pub, fdds::Subscriber* sub,
             const RecipientSelection& recipient, const WriteAccess& access = {}) {
    return std::apply(
        [&](auto&... channel) {
          std::size_t i = 0;
          return (start_one(channel, participant, pub, sub, recipient, access, i++) && ...);
        },
        channels_);
  }
  void stop() {
    std::apply([](auto&... channel) { (channel.stop(), ...); }, channels_);
  }
  // A hosting participant (RecipientSelection::hosting): the addressed topics' readers take what
  // is for one of `robots` from now on.
  bool set_recipients(const std::vector<std::string>& robots) {
    std::size_t i = 0;
    return std::apply(
        [&](auto&... channel) { return ((!Channels::kAddressed[i++] || channel.set_recipients(robots)) && ...); },
        channels_);
  }
  // A message addressed to a participant we heard (heard()) first waits, up to kReplyWait, for
  // that participant's reader: discovery matches each direction on its own, so an auctioneer
  // whose announcement reached us may not be reached by our bid writer yet, and a VOLATILE
  // sample written then is lost to it. It does not wait for a participant gone (none of its
  // writers matched with our readers), nor again on a topic where it waited in vain.
  bool write(const AuctionMessage& m) {
    return std::visit(
        [&](const auto& plain) {
          auto& channel = std::get<ChannelFor<std::decay_t<decltype(plain)>>>(channels_);
          if (const std::string& to = recipient_of(m); !to.empty()) await_reader(channel, to, topic_of(m));
          auto wire = to_wire(plain);
          return channel.write(wire);
        },
        m);
  }
  // `name` (an auction message's sender, once the data plane admitted it) speaks from `peer`.
  void heard(const std::string& name, const std::string& peer) {
    const auto key = participant_key(peer);
    if (!key) return;
    std::lock_guard<std::mutex> lock(speakers_mutex_);
    if (speakers_.size() >= kSpeakers && speakers_.count(name) == 0) speakers_.clear();
    speakers_[name] = *key;
  }
  // Readers matched with this participant's writer on `topic`, and writers with its reader.
  std::size_t matched_readers(AuctionTopic topic) const {
    return count(topic, [](const auto& channel) { return channel.matched(); });
  }
  std::size_t matched_writers(AuctionTopic topic) const {
    return count(topic, [](const auto& channel) { return channel.matched_writers(); });
  }
  bool has_writer(AuctionTopic topic) const {
    return count(topic, [](const auto& channel) { return channel.has_writer() ? std::size_t{1} : 0; }) == 1;
  }
  // Waits up to `seconds` until what was written on `topic` is acknowledged by every reader.
  bool wait_acked(AuctionTopic topic, double seconds) const {
    return count(topic, [&](const auto& channel) { return channel.wait_acked(seconds) ? std::size_t{1} : 0; }) == 1;
  }
  // Whether participant `p` is matched both ways on every auction topic: whatever either of us
  // sends the other on them now arrives (or is repaired).
  // `writes(topic)`: whether p writes there (its role's permissions; every topic without security).
  bool matched_both_ways(const ParticipantKey& p, const std::function<bool(const char* topic)>& writes = {}) const {
    std::size_t i = 0;
    return std::apply(
        [&](const auto&... channel) {
          return ((channel.matched_both_ways(p, !writes || writes(kAuctionTopicNames[i++]))) && ...);
        },
        channels_);
  }
  // Every message with the participant that wrote it.
  void on_message_from(std::function<void(const AuctionMessage&, const ParticipantKey&)> callback) {
    std::apply(
        [&](auto&... channel) {
          (channel.on_message_from([callback](const auto& wire, const ParticipantKey& from) {
             if (callback) callback(AuctionMessage(from_wire(wire)), from);
           }),
           ...);
        },
        channels_);
  }

 private:
  static constexpr double kReplyWait = 1.0;   // seconds
  static constexpr std::size_t kSpeakers = 4096;  // names remembered; past it, forgotten at once

  template <class C>
  void await_reader(const C& channel, const std::string& to, AuctionTopic topic) {
    ParticipantKey peer{};
    {
      std::lock_guard<std::mutex> lock(speakers_mutex_);
      auto it = speakers_.find(to);
      if (it == speakers_.end() || given_up_.count({it->second, topic}) != 0) return;
      peer = it->second;
    }
    if (!channel.has_writer()) return;  // created by this write (access control): matched later anyway
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kReplyWait);
    while (!channel.reaches(peer) && hears(peer)) {
      if (std::chrono::steady_clock::now() >= deadline) {
        std::lock_guard<std::mutex> lock(speakers_mutex_);
        if (given_up_.size() >= kSpeakers) given_up_.clear();
        given_up_.insert({peer, topic});
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  // Whether some writer of `peer` is matched with one of our readers: it is still there.
  bool hears(const ParticipantKey& peer) const {
    return std::apply([&](const auto&... channel) { return (channel.hears(peer) || ...); }, channels_);
  }

  template <class V>
  struct ChannelsOf;
  template <class... Plain>
  struct ChannelsOf<std::variant<Plain...>> {
    using type = std::tuple<ChannelFor<Plain>...>;
    static constexpr bool kAddressed[] = {comutar::kAddressed<Plain>...};  // filtered by recipient
  };
  using Channels = ChannelsOf<AuctionMessage>;

  template <class F>
  std::size_t count(AuctionTopic topic, F of) const {
    std::size_t n = 0, i = 0;
    std::apply([&](const auto&... channel) { ((n = i++ == static_cast<std::size_t>(topic) ? of(channel) : n), ...); },
               channels_);
    return n;
  }
  template <class C>
  static bool start_one(C& channel, fdds::DomainParticipant* participant, fdds::Publisher* pub,
                        fdds::Subscriber* sub, const RecipientSelection& recipient, const WriteAccess& access,
                        std::size_t index) {
    return channel.start(participant, pub, sub, kAuctionTopicNames[index], kDepth,
                         Channels::kAddressed[index] ? recipient : RecipientSelection{}, C::Kind::kMessages,
                         access.now(kAuctionTopicNames[index]));
  }

  Channels::type channels_;
  std::mutex speakers_mutex_;
  std::map<std::string, ParticipantKey> speakers_;              // sender name -> its participant
  std::set<std::pair<ParticipantKey, AuctionTopic>> given_up_;  // waited for in vain
};

}  // namespace comutar::dds
