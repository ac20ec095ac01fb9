#include "dataplane/auction_messages.hpp"

#include <type_traits>

namespace comutar {

namespace {

// Each role's sender field.
template <class M>
constexpr std::string M::*kSender = nullptr;
template <>
constexpr std::string AnnounceMessage::*kSender<AnnounceMessage> = &AnnounceMessage::auctioneer;
template <>
constexpr std::string BidsMessage::*kSender<BidsMessage> = &BidsMessage::bidder;
template <>
constexpr std::string AwardMessage::*kSender<AwardMessage> = &AwardMessage::auctioneer;
template <>
constexpr std::string StartedMessage::*kSender<StartedMessage> = &StartedMessage::robot;
template <>
constexpr std::string WithdrawMessage::*kSender<WithdrawMessage> = &WithdrawMessage::auctioneer;
template <>
constexpr std::string RequestMessage::*kSender<RequestMessage> = &RequestMessage::requester;
template <>
constexpr std::string OfferMessage::*kSender<OfferMessage> = &OfferMessage::producer;
template <>
constexpr std::string ReleaseMessage::*kSender<ReleaseMessage> = &ReleaseMessage::requester;
template <>
constexpr std::string ProgressMessage::*kSender<ProgressMessage> = &ProgressMessage::robot;
template <>
constexpr std::string ProgressAckMessage::*kSender<ProgressAckMessage> = &ProgressAckMessage::auctioneer;

const std::string kEveryone;

template <class M>
const std::string& recipient_field(const M& m) {
  if constexpr (kAddressed<M>) {
    return m.recipient;
  } else {
    return kEveryone;
  }
}

}  // namespace

const std::string& sender_of(const AuctionMessage& m) {
  return std::visit([](const auto& x) -> const std::string& { return x.*kSender<std::decay_t<decltype(x)>>; }, m);
}

void set_sender(AuctionMessage& m, const std::string& sender) {
  std::visit([&](auto& x) { x.*kSender<std::decay_t<decltype(x)>> = sender; }, m);
}

const std::string& recipient_of(const AuctionMessage& m) {
  return std::visit([](const auto& x) -> const std::string& { return recipient_field(x); }, m);
}

}  // namespace comutar
