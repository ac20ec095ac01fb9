// The auction's messages between their plain structs (dataplane/auction_messages.hpp) and their
// generated DDS types (idl/comutar/msg/Auction.idl): one place for every field of the auction's topics, in
// both directions. An enum value off the IDL's closed set reads as the safe side (a refusal, a
// declined offer, a single-task round).
#pragma once

#include "comutar/msg/AuctionPubSubTypes.h"
#include "dataplane/auction_messages.hpp"

namespace comutar {

msg::Announcement to_wire(const AnnounceMessage& a);
AnnounceMessage from_wire(const msg::Announcement& m);
msg::BidReply to_wire(const BidsMessage& b);
BidsMessage from_wire(const msg::BidReply& m);
msg::Award to_wire(const AwardMessage& a);
AwardMessage from_wire(const msg::Award& m);
msg::StartReport to_wire(const StartedMessage& s);
StartedMessage from_wire(const msg::StartReport& m);
msg::Withdrawal to_wire(const WithdrawMessage& w);
WithdrawMessage from_wire(const msg::Withdrawal& m);
msg::ProducerRequest to_wire(const RequestMessage& r);
RequestMessage from_wire(const msg::ProducerRequest& m);
msg::OfferReply to_wire(const OfferMessage& o);
OfferMessage from_wire(const msg::OfferReply& m);
msg::OfferRelease to_wire(const ReleaseMessage& r);
ReleaseMessage from_wire(const msg::OfferRelease& m);
msg::ProgressReport to_wire(const ProgressMessage& p);
ProgressMessage from_wire(const msg::ProgressReport& m);
msg::ProgressAck to_wire(const ProgressAckMessage& a);
ProgressAckMessage from_wire(const msg::ProgressAck& m);

}  // namespace comutar
