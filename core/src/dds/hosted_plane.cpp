// Listeners on one participant, and the robots it hosts (DataPlane::host, `comutar fleet`).
// Every message the participant reads is decoded once and handed to each listener; an auction
// message addressed to one robot (a bid's auctioneer, an award's winner, an offer's requester)
// reaches that robot's listener only, as the recipient filter of a participant of its own would.
// A hosting participant (DataPlaneOptions::hosting) filters its readers for the set of robots it
// hosts, so what is for none of them (their own bids to an auctioneer) is not even delivered.
#include <algorithm>

#include <spdlog/spdlog.h>

#include "dds/dds_data_plane.hpp"
#include "dds/framework_codec.hpp"

namespace comutar::dds {

template <class F>
std::vector<DdsDataPlane::Call<F>> DdsDataPlane::callbacks(F Listeners::*field, const std::string& to) {
  std::vector<Call<F>> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& l : listeners_) {
    const F& f = (*l).*field;
    if (!f || (!to.empty() && !l->robot.empty() && l->robot != to)) continue;
    l->running.push_back(std::this_thread::get_id());
    out.emplace_back(*this, l, f);
  }
  return out;
}

void DdsDataPlane::finished(Listeners& l) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = std::find(l.running.begin(), l.running.end(), std::this_thread::get_id());
    if (it != l.running.end()) l.running.erase(it);
  }
  idle_.notify_all();
}

void DdsDataPlane::wait_idle(Listeners& l) {
  const auto me = std::this_thread::get_id();
  std::unique_lock<std::mutex> lock(mutex_);
  if (std::find(l.running.begin(), l.running.end(), me) != l.running.end()) return;
  idle_.wait(lock, [&] { return l.running.empty(); });
}

void DdsDataPlane::resync_queries() {
  queries_.on_message([this](const msg::QueryRequest& m) {
    auto cbs = callbacks(&Listeners::query);
    if (cbs.empty()) return;
    const QueryRequestMessage r = from_wire(m);
    for (auto& cb : cbs) cb(r);
  });
}

void DdsDataPlane::resync_answers() {
  answers_.on_message([this](const msg::QueryAnswer& m) {
    auto cbs = callbacks(&Listeners::answer);
    if (cbs.empty()) return;
    const QueryAnswerMessage a = from_wire(m);
    for (auto& cb : cbs) cb(a);
  });
}

void DdsDataPlane::resync_auction() {
  auction_.on_message_from([this](const AuctionMessage& m, const ParticipantKey& from) { guard_->admit(m, peer_id(from), deliver_); });
}

void DdsDataPlane::resync_demands() {
  demands_.on_message_from([this](const msg::DemandMessage& m, const ParticipantKey& from) {
    if (auto d = from_wire(m)) guard_->admit(*d, peer_id(from), deliver_);
  });
}

void DdsDataPlane::set_presence(Listeners& l, std::function<void(PresenceChange, const RobotPresence&)> cb) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    l.presence = cb;
  }
  wait_idle(l);
  // Robots discovered before the callback was set are reported as joining now.
  if (cb) {
    for (const auto& r : book_->robots()) cb(PresenceChange::kJoined, r);
  }
}

template <class F>
void DdsDataPlane::set_listener(Listeners& l, F Listeners::*field, F cb, void (DdsDataPlane::*resync)()) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    l.*field = std::move(cb);
  }
  (this->*resync)();  // no channel's thread runs the old one from here on
  wait_idle(l);       // nor any other thread (what the presence reader releases)
}

void DdsDataPlane::set_query(Listeners& l, std::function<void(const QueryRequestMessage&)> cb) {
  set_listener(l, &Listeners::query, std::move(cb), &DdsDataPlane::resync_queries);
}

void DdsDataPlane::set_answer(Listeners& l, std::function<void(const QueryAnswerMessage&)> cb) {
  set_listener(l, &Listeners::answer, std::move(cb), &DdsDataPlane::resync_answers);
}

void DdsDataPlane::set_auction(Listeners& l, std::function<void(const AuctionMessage&)> cb) {
  set_listener(l, &Listeners::auction, std::move(cb), &DdsDataPlane::resync_auction);
}

void DdsDataPlane::set_demand(Listeners& l, std::function<void(const DemandMessage&)> cb) {
  set_listener(l, &Listeners::demand, std::move(cb), &DdsDataPlane::resync_demands);
}

void DdsDataPlane::deliver(const MessageGuard::Message& m, const PeerId& from) {
  if (const auto* a = std::get_if<AuctionMessage>(&m)) {
    auction_.heard(sender_of(*a), from);  // where replies to it go (AuctionChannels::write)
    for (auto& cb : callbacks(&Listeners::auction, recipient_of(*a))) cb(*a);
  }
  if (const auto* d = std::get_if<DemandMessage>(&m)) {
    for (auto& cb : callbacks(&Listeners::demand)) cb(*d);
  }
}

void DdsDataPlane::report(PresenceBook::Changes changes) {
  if (!changes.events.empty()) {
    for (auto& cb : callbacks(&Listeners::presence)) {
      cb.with([&](const auto& f) {
        for (const auto& [change, robot] : changes.events) f(change, robot);
      });
    }
  }
  for (auto& [m, peer] : changes.ready) guard_->admit(std::move(m), peer, deliver_);
}

void DdsDataPlane::refilter() {
  if (!options_.hosting) return;
  std::lock_guard<std::mutex> one_at_a_time(refilter_mutex_);
  std::vector<std::string> robots;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& l : listeners_) {
      if (!l->robot.empty()) robots.push_back(l->robot);
    }
  }
  if (!auction_.set_recipients(robots)) spdlog::error("cannot filter the auction topics for the robots hosted here");
}

void DdsDataPlane::detach(const std::shared_ptr<Listeners>& l) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::erase(listeners_, l);
  }
  refilter();
  resync_queries();
  resync_answers();
  resync_auction();
  resync_demands();
  wait_idle(*l);
}

namespace {

// A robot hosted on another plane's participant: its own presence writer and callbacks; every
// endpoint, topic and thread is the host's. The host outlives it.
class HostedPlane final : public DataPlane {
 public:
  HostedPlane(DdsDataPlane& host, std::string robot, std::shared_ptr<Listeners> listeners)
      : host_(host), robot_(std::move(robot)), listeners_(std::move(listeners)) {}
  ~HostedPlane() override {
    host_.detach(listeners_);
    leave_now();
    host_.forget_hosted_node(robot_);
  }

  Result<std::unique_ptr<SampleWriter>> create_writer(const std::string& topic, const std::string& type_name,
                                                      const ConnectionQos& qos) override {
    return host_.create_writer_of(robot_, topic, type_name, qos);
  }
  Result<std::unique_ptr<SampleReader>> create_reader(const std::string& topic, const std::string& type_name,
                                                      const ConnectionQos& qos, ReaderEvents events) override {
    return host_.create_reader_of(robot_, topic, type_name, qos, std::move(events));
  }
  Status announce(const RobotPresence& robot) override {
    if (robot.robot_id != robot_) {
      return Error(ErrorCode::kInvalidArgument, "the plane hosted for robot '" + robot_ + "' cannot announce robot '" + robot.robot_id + "'");
    }
    std::lock_guard<std::mutex> lock(mutex_);
    const bool first = announcer_ == nullptr;
    COMUTAR_RETURN_IF_ERROR(host_.announce_on(announcer_, robot));
    if (first && announcer_ != nullptr) host_.claim_for_ros(robot_, announcer_->guid());  // its node's writer
    return {};
  }
  void on_presence(std::function<void(PresenceChange, const RobotPresence&)> cb) override { host_.set_presence(*listeners_, std::move(cb)); }
  std::vector<RobotPresence> robots() const override { return host_.robots(); }
  std::vector<PresenceConflict> presence_conflicts() const override { return host_.presence_conflicts(); }
  Status send_query(const QueryRequestMessage& request) override { return host_.send_query(request); }
  Status send_answer(const QueryAnswerMessage& answer) override { return host_.send_answer(answer); }
  void on_query(std::function<void(const QueryRequestMessage&)> cb) override { host_.set_query(*listeners_, std::move(cb)); }
  void on_answer(std::function<void(const QueryAnswerMessage&)> cb) override { host_.set_answer(*listeners_, std::move(cb)); }
  Status send_auction(const AuctionMessage& message) override { return host_.send_auction(message); }
  void on_auction(std::function<void(const AuctionMessage&)> cb) override { host_.set_auction(*listeners_, std::move(cb)); }
  std::size_t auction_readers(AuctionTopic topic) const override { return host_.auction_readers(topic); }
  std::size_t auction_writers(AuctionTopic topic) const override { return host_.auction_writers(topic); }
  bool auction_matched(const std::string& robot_id) const override { return host_.auction_matched(robot_id); }
  std::size_t participants_of(const std::set<std::string>& robots) const override { return host_.participants_of(robots); }
  bool flush_auction(AuctionTopic topic, double seconds) const override { return host_.flush_auction(topic, seconds); }
  Status send_demand(const DemandMessage& message) override { return host_.send_demand(message); }
  void on_demand(std::function<void(const DemandMessage&)> cb) override { host_.set_demand(*listeners_, std::move(cb)); }
  Result<TaskTopics*> tasks() override { return host_.tasks(); }
  Result<ClockTopic*> clock() override { return host_.clock(); }
  Result<RobotStateTopic*> robot_states() override { return host_.robot_states(); }
  // Each hosted robot is a ROS 2 node of its own on the participant (docs/fleet.md), with its
  // own readers and writers; the shared endpoints are the participant's node's.
  Status advertise_ros_node(const std::string& name, const std::string& ns) override {
    return host_.advertise_hosted_node(robot_, name, ns);
  }
  std::string describe() const override { return "robot '" + robot_ + "' hosted on " + host_.describe(); }
  // This robot's presence goes at once; the participant, and the robots it hosts, stay.
  void leave_now() override {
    std::lock_guard<std::mutex> lock(mutex_);
    host_.retire_announcer(announcer_);
  }
  Result<std::unique_ptr<DataPlane>> host(const std::string& robot_id) override { return host_.host(robot_id); }

 private:
  DdsDataPlane& host_;
  const std::string robot_;
  const std::shared_ptr<Listeners> listeners_;
  std::mutex mutex_;  // announcer_
  fdds::DataWriter* announcer_ = nullptr;
};

}  // namespace

Result<std::unique_ptr<DataPlane>> DdsDataPlane::host(const std::string& robot_id) {
  if (security_.identity) {
    return Error(ErrorCode::kFailedPrecondition, "cannot host robot '" + robot_id +
                                                     "' on this participant under DDS Security: its certificate names one robot, "
                                                     "whose peers drop what another name says (run the robot as its own process)");
  }
  if (!options_.auction_recipient.empty()) {
    return Error(ErrorCode::kFailedPrecondition, "cannot host robot '" + robot_id + "': this participant's auction readers take only what is for '" +
                                                     options_.auction_recipient + "'");
  }
  if (robot_id.empty()) return Error(ErrorCode::kInvalidArgument, "a hosted robot needs an id");
  auto listeners = std::make_shared<Listeners>();
  listeners->robot = robot_id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (std::ranges::any_of(listeners_, [&](const auto& l) { return l->robot == robot_id; })) {
      return Error(ErrorCode::kAlreadyExists, "robot '" + robot_id + "' is hosted on this participant already");
    }
    listeners_.push_back(listeners);
  }
  refilter();  // before its presence is heard, so that what is addressed to it passes
  return std::unique_ptr<DataPlane>(std::make_unique<HostedPlane>(*this, robot_id, std::move(listeners)));
}

}  // namespace comutar::dds
