#include "dds/auction_codec.hpp"

#include <utility>

namespace comutar {

namespace {

msg::RoundKind to_wire(RoundKind k) { return k == RoundKind::kJoint ? msg::RoundKind::JOINT : msg::RoundKind::SINGLE_TASK; }
RoundKind from_wire(msg::RoundKind k) { return k == msg::RoundKind::JOINT ? RoundKind::kJoint : RoundKind::kSingleTask; }

}  // namespace

msg::Announcement to_wire(const AnnounceMessage& a) {
  msg::Announcement m;
  m.auction_id(a.auction_id);
  m.auctioneer(a.auctioneer);
  m.round(to_wire(a.round));
  m.deadline(a.deadline);
  m.excluded(a.excluded);
  for (const AnnounceMessage::Task& t : a.tasks) {
    msg::AnnouncedTask w;
    w.task_id(t.task_id);
    w.task_kind(t.task_kind);
    w.params_json(t.params_json);
    m.tasks().push_back(std::move(w));
  }
  return m;
}

AnnounceMessage from_wire(const msg::Announcement& m) {
  AnnounceMessage a{m.auction_id(), m.auctioneer(), from_wire(m.round()), m.deadline(), m.excluded(), {}};
  for (const msg::AnnouncedTask& t : m.tasks()) a.tasks.push_back({t.task_id(), t.task_kind(), t.params_json()});
  return a;
}

msg::BidReply to_wire(const BidsMessage& b) {
  msg::BidReply m;
  m.recipient(b.recipient);
  m.bidder(b.bidder);
  m.auction_id(b.auction_id);
  m.round(to_wire(b.round));
  for (const BidsMessage::Entry& e : b.answers) {
    msg::TaskAnswer w;
    w.task_id(e.task_id);
    w.answer(e.answer == BidsMessage::Answer::kBid ? msg::AnswerKind::BID : msg::AnswerKind::REFUSAL);
    w.instance(e.instance);
    w.cost(e.cost);
    w.members(e.members);
    w.held(e.held);
    w.reason(e.reason);
    m.answers().push_back(std::move(w));
  }
  return m;
}

BidsMessage from_wire(const msg::BidReply& m) {
  BidsMessage b{m.recipient(), m.bidder(), m.auction_id(), from_wire(m.round()), {}};
  for (const msg::TaskAnswer& w : m.answers()) {
    const auto answer = w.answer() == msg::AnswerKind::BID ? BidsMessage::Answer::kBid : BidsMessage::Answer::kRefusal;
    b.answers.push_back({w.task_id(), answer, w.instance(), w.cost(), w.members(), w.held(), w.reason()});
  }
  return b;
}

msg::Award to_wire(const AwardMessage& a) {
  msg::Award m;
  m.auction_id(a.auction_id);
  m.auctioneer(a.auctioneer);
  m.round(to_wire(a.round));
  for (const AwardMessage::Entry& e : a.awards) {
    msg::TaskAward w;
    w.task_id(e.task_id);
    w.bidder(e.bidder);
    w.instance(e.instance);
    w.cost(e.cost);
    w.members(e.members);
    w.held(e.held);
    m.awards().push_back(std::move(w));
  }
  m.holder_lease(a.holder_lease);
  return m;
}

AwardMessage from_wire(const msg::Award& m) {
  AwardMessage a{m.auction_id(), m.auctioneer(), from_wire(m.round()), {}};
  for (const msg::TaskAward& w : m.awards()) {
    a.awards.push_back({w.task_id(), w.bidder(), w.instance(), w.cost(), w.members(), w.held()});
  }
  a.holder_lease = m.holder_lease();
  return a;
}

msg::StartReport to_wire(const StartedMessage& s) {
  msg::StartReport m;
  m.recipient(s.recipient);
  m.robot(s.robot);
  m.auction_id(s.auction_id);
  m.round(to_wire(s.round));
  for (const StartedMessage::Task& t : s.tasks) {
    msg::TaskStart w;
    w.task_id(t.task_id);
    w.failed(t.failed);
    m.tasks().push_back(std::move(w));
  }
  return m;
}

StartedMessage from_wire(const msg::StartReport& m) {
  StartedMessage s{m.recipient(), m.robot(), m.auction_id(), from_wire(m.round()), {}};
  for (const msg::TaskStart& w : m.tasks()) s.tasks.push_back({w.task_id(), w.failed()});
  return s;
}

msg::Withdrawal to_wire(const WithdrawMessage& w) {
  msg::Withdrawal m;
  m.task_id(w.task_id);
  m.auctioneer(w.auctioneer);
  m.auction_id(w.auction_id);
  return m;
}

WithdrawMessage from_wire(const msg::Withdrawal& m) { return {m.task_id(), m.auctioneer(), m.auction_id()}; }

msg::ProducerRequest to_wire(const RequestMessage& r) {
  msg::ProducerRequest m;
  m.request_id(r.request_id);
  m.requester(r.requester);
  m.auction_id(r.auction_id);
  m.task_id(r.task_id);
  m.depth(r.depth);
  m.deadline(r.deadline);
  m.type_name(r.type_name);
  m.from_action(r.from_action);
  return m;
}

RequestMessage from_wire(const msg::ProducerRequest& m) {
  return {m.request_id(), m.requester(), m.auction_id(), m.task_id(), m.depth(), m.deadline(), m.type_name(),
          m.from_action()};
}

msg::OfferReply to_wire(const OfferMessage& o) {
  msg::OfferReply m;
  m.recipient(o.recipient);
  m.producer(o.producer);
  m.request_id(o.request_id);
  m.auction_id(o.auction_id);
  m.task_id(o.task_id);
  m.answer(o.offered ? msg::OfferKind::OFFERED : msg::OfferKind::DECLINED);
  m.instance(o.instance);
  m.port(o.port);
  m.type_name(o.type_name);
  m.topic(o.topic);
  m.cost(o.cost);
  m.members(o.members);
  m.reason(o.reason);
  return m;
}

OfferMessage from_wire(const msg::OfferReply& m) {
  return {m.recipient(), m.producer(), m.request_id(), m.auction_id(), m.task_id(),
          m.answer() == msg::OfferKind::OFFERED, m.instance(), m.port(), m.type_name(), m.topic(),
          m.cost(), m.members(), m.reason()};
}

msg::OfferRelease to_wire(const ReleaseMessage& r) {
  msg::OfferRelease m;
  m.recipient(r.recipient);
  m.requester(r.requester);
  m.task_id(r.task_id);
  m.instance(r.instance);
  return m;
}

ReleaseMessage from_wire(const msg::OfferRelease& m) { return {m.recipient(), m.requester(), m.task_id(), m.instance()}; }

msg::ProgressReport to_wire(const ProgressMessage& p) {
  msg::ProgressReport m;
  m.robot(p.robot);
  m.seq(p.seq);
  m.task_id(p.task_id);
  m.auction_id(p.auction_id);
  m.lead(p.lead);
  m.progress(p.progress);
  m.remaining_json(p.remaining_json);
  m.failed(p.failed);
  m.active(p.active);
  m.window().sampled(p.window.sampled);
  m.window().outside(p.window.outside);
  m.window().blocked(p.window.blocked);
  m.window().refused(p.window.refused);
  m.window().admissible(p.window.admissible);
  m.motion().stalls(p.motion.stalls);
  m.motion().stopped(p.motion.stopped);
  m.motion().still_for(p.motion.still_for);
  m.motion().still_because(p.motion.still_because);
  return m;
}

ProgressMessage from_wire(const msg::ProgressReport& m) {
  const msg::MotionWindow& w = m.window();
  const msg::MotionState& s = m.motion();
  return {m.robot(),  m.seq(),    m.task_id(), m.auction_id(), m.lead(), m.progress(), m.remaining_json(), m.failed(),
          m.active(), {w.sampled(), w.outside(), w.blocked(), w.refused(), w.admissible()},
          {s.stalls(), s.stopped(), s.still_for(), s.still_because()}};
}

msg::ProgressAck to_wire(const ProgressAckMessage& a) {
  msg::ProgressAck m;
  m.recipient(a.recipient);
  m.auctioneer(a.auctioneer);
  m.task_id(a.task_id);
  m.auction_id(a.auction_id);
  m.seq(a.seq);
  m.lease(a.lease);
  return m;
}

ProgressAckMessage from_wire(const msg::ProgressAck& m) {
  return {m.recipient(), m.auctioneer(), m.task_id(), m.auction_id(), m.seq(), m.lease()};
}

}  // namespace comutar
