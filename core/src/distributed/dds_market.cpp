#include "distributed/dds_market.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

namespace comutar {

using nlohmann::json;

std::string params_to_json(const Parameters& params) {
  json j = json::object();
  for (const auto& [name, v] : params.values()) {
    std::visit([&, n = name](const auto& x) { j[n] = x; }, v);
  }
  return j.dump();
}

Result<Parameters> params_from_json(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return Error(ErrorCode::kInvalidArgument, "task parameters are not a JSON object: " + text.substr(0, 80));
  }
  std::map<std::string, ParamValue, std::less<>> values;
  for (const auto& [name, v] : j.items()) {
    if (v.is_boolean()) {
      values[name] = v.get<bool>();
    } else if (v.is_number_integer()) {
      values[name] = v.get<std::int64_t>();
    } else if (v.is_number()) {
      values[name] = v.get<double>();
    } else if (v.is_string()) {
      values[name] = v.get<std::string>();
    } else {
      return Error(ErrorCode::kInvalidArgument, "task parameter '" + name + "' is not a boolean, number or string");
    }
  }
  return Parameters(std::move(values));
}

namespace {

using SteadyClock = std::chrono::steady_clock;

// Rounds awaiting their award that a robot keeps track of (a flood of announcements is not
// remembered past it; their holds still lapse after hold_timeout).
constexpr std::size_t kUnawardedRounds = 100000;

// An input fed from another robot's output over the data plane: a connection for the query
// "this type, from the last second, for as long as the task runs", newest sample only (best
// effort). The member's input is its latest sample; a reliable, in-order feed held every later
// sample back behind a lost one until it was repaired, which under packet loss starved Fig. 6's
// pusher of the imported box pose (issue #16).
class DdsFeed final : public InputFeed {
 public:
  static std::shared_ptr<DdsFeed> open(QueryService& queries, const ProducerOffer& p) {
    auto feed = std::shared_ptr<DdsFeed>(new DdsFeed(p));
    Query q;
    q.type = p.type;
    q.time = TimeWindow{0.0, -1.0};
    q.duration = 365.0 * 24 * 3600;  // the connection lasts until the feed is disconnected
    QueryAnswerMessage answer;
    answer.producer = p.robot;
    answer.instance = p.instance;
    answer.topic = output_topic(p.robot, p.instance, p.port);
    answer.type_name = p.type;
    answer.accepted = true;
    answer.cost = p.cost;
    ReaderEvents events;
    std::weak_ptr<DdsFeed> weak = feed;
    events.on_sample = [weak](const Sample& s) {
      if (auto f = weak.lock()) {
        MutexLock lock(f->mutex_);
        f->latest_ = s;
      }
    };
    events.on_liveliness = [weak](int alive) {
      if (auto f = weak.lock(); f && alive == 0) {
        MutexLock lock(f->mutex_);
        f->latest_.reset();  // the producer's process is gone: its last sample says nothing now
      }
    };
    auto c = queries.connect(q, answer, std::move(events), /*latest_only=*/true);
    if (!c) {
      spdlog::error("cannot connect to {}: {}", answer.topic, c.error().message());
      return feed;  // feeds nothing: the consumer's chain is declared failed for lack of input
    }
    feed->connection_ = *c;
    return feed;
  }
  ~DdsFeed() override {
    if (connection_) connection_->close();
  }
  std::optional<Sample> latest() const override {
    MutexLock lock(mutex_);
    return latest_;
  }
  std::string describe() const override { return producer_.robot + "/" + producer_.instance + "/" + producer_.port; }

 private:
  explicit DdsFeed(ProducerOffer p) : producer_(std::move(p)) {}
  ProducerOffer producer_;
  std::shared_ptr<Connection> connection_;
  mutable Mutex mutex_;
  std::optional<Sample> latest_ COMUTAR_GUARDED_BY(mutex_);
};

}  // namespace

DdsMarket::DdsMarket(DataPlane& plane, std::string id, AuctionParticipant* local, QueryService* queries, Clock clock,
                     DdsMarketOptions options)
    : plane_(plane), id_(std::move(id)), local_(local), queries_(queries), clock_(std::move(clock)),
      options_(options) {
  if (!clock_) {
    const auto start = SteadyClock::now();
    clock_ = [start] { return std::chrono::duration<double>(SteadyClock::now() - start).count(); };
  }
  if (local_ != nullptr) {
    threads_.emplace_back([this] { serial_loop(); });
    threads_.emplace_back([this] { announce_loop(); });
    threads_.emplace_back([this] { standstill_loop(); });
    for (std::size_t i = 0; i < std::max<std::size_t>(1, options_.workers); ++i) {
      threads_.emplace_back([this] { pool_loop(); });
    }
  } else {
    threads_.emplace_back([this] { pool_loop(); });  // an auctioneer's sends from receive(): acknowledgements
  }
  plane_.on_auction([this, guard = guard_](const AuctionMessage& m) {
    MutexLock lock(guard->mutex);
    if (guard->alive) receive(m);
  });
}

DdsMarket::~DdsMarket() {
  plane_.on_auction({});
  {
    MutexLock lock(guard_->mutex);
    guard_->alive = false;
  }
  {
    MutexLock lock(queue_mutex_);
    stopping_ = true;
  }
  for (auto* cv : {&serial_changed_, &announces_changed_, &requests_changed_, &stop_changed_}) cv->notify_all();
  {
    MutexLock lock(mutex_);
    for (const auto& [key, c] : collectors_) c->changed.notify_all();
  }
  for (auto& t : threads_) t.join();
}

double DdsMarket::window_at(int depth) const { return bid_window() * std::pow(0.5, depth); }

std::set<std::string> DdsMarket::live_robots() const {
  std::set<std::string> out;
  for (const RobotPresence& p : plane_.robots()) out.insert(p.robot_id);
  return out;
}

std::size_t DdsMarket::open_rounds() const {
  const auto now = SteadyClock::now();
  MutexLock lock(mutex_);
  return static_cast<std::size_t>(std::count_if(open_rounds_.begin(), open_rounds_.end(),
                                                [&](const auto& r) { return r.second > now; }));
}

DdsMarket::Stats DdsMarket::stats() const {
  MutexLock lock(mutex_);
  return stats_;
}

void DdsMarket::on_event(std::function<void(const std::string&)> callback) {
  MutexLock lock(mutex_);
  on_event_ = std::move(callback);
}

std::chrono::steady_clock::time_point DdsMarket::after(double seconds) {
  return SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(seconds));
}

void DdsMarket::wait_for_peers(AuctionTopic out, AuctionTopic back, double window) const {
  const auto deadline = after(window);
  for (;;) {
    const auto live = live_robots();
    // A reader and a writer per participant (robots hosted together share theirs), and our own.
    const std::size_t need = plane_.participants_of(live) + (live.count(id_) != 0 ? 0 : 1);
    if ((plane_.auction_readers(out) >= need && plane_.auction_writers(back) >= need) ||
        SteadyClock::now() >= deadline) {
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void DdsMarket::send(AuctionMessage m) {
  if (sender_of(m).empty()) set_sender(m, id_);
  if (local_ != nullptr) note_answer(m);
  Status s = plane_.send_auction(m);
  if (!s.ok()) spdlog::error("[{}] {}", id_, s.message());
}

namespace {

// The round a message counts toward: its task's, or a joint round's own.
const std::string& count_key(const AuctionMessage& m) {
  auto either = [](const std::string& task, const std::string& round) -> const std::string& {
    return task.empty() ? round : task;
  };
  if (const auto* a = std::get_if<AnnounceMessage>(&m)) {
    return a->round == RoundKind::kSingleTask && !a->tasks.empty() ? a->tasks[0].task_id : a->auction_id;
  }
  if (const auto* b = std::get_if<BidsMessage>(&m)) {
    return b->round == RoundKind::kSingleTask && !b->answers.empty() ? b->answers[0].task_id : b->auction_id;
  }
  if (const auto* a = std::get_if<AwardMessage>(&m)) {
    return a->round == RoundKind::kSingleTask && !a->awards.empty() ? a->awards[0].task_id : a->auction_id;
  }
  if (const auto* s = std::get_if<StartedMessage>(&m)) {
    return s->round == RoundKind::kSingleTask && !s->tasks.empty() ? s->tasks[0].task_id : s->auction_id;
  }
  if (const auto* w = std::get_if<WithdrawMessage>(&m)) return w->task_id;
  if (const auto* r = std::get_if<RequestMessage>(&m)) return either(r->task_id, r->auction_id);
  if (const auto* o = std::get_if<OfferMessage>(&m)) return either(o->task_id, o->auction_id);
  if (const auto* r = std::get_if<ReleaseMessage>(&m)) return r->task_id;
  if (const auto* p = std::get_if<ProgressMessage>(&m)) return either(p->task_id, p->auction_id);
  const auto& k = std::get<ProgressAckMessage>(m);
  return either(k.task_id, k.auction_id);
}

// The collector an answer belongs to (bids: the round; offers: the request; start reports: the
// round's award); none for what is not an answer.
std::optional<std::string> collector_key(const AuctionMessage& m) {
  if (const auto* b = std::get_if<BidsMessage>(&m)) return b->auction_id;
  if (const auto* o = std::get_if<OfferMessage>(&m)) return o->request_id;
  if (const auto* s = std::get_if<StartedMessage>(&m)) return s->auction_id + "/award";
  return std::nullopt;
}

}  // namespace

// A robot's report (the auctioneer side: booked, and acknowledged when its holding is
// confirmed here) or an acknowledgement of the local robot's report (its holding's lease).
// `reply`: the acknowledgement, or the withdraw again of a round this task no longer has.
bool DdsMarket::book_report(const AuctionMessage& m, std::optional<AuctionMessage>& reply) {
  if (const auto* p = std::get_if<ProgressMessage>(&m)) {
    Report r{p->robot,          p->lead,       p->progress, p->remaining_json, p->failed, clock_(),
             SteadyClock::now(), p->auction_id, p->active,   p->seq,            p->window, p->motion};
    if (auto last = latest_.find(p->robot); last != latest_.end()) {
      report_gaps_[p->robot].observe(r.received - last->second.received);
    }
    latest_[p->robot] = r;
    if (!p->task_id.empty()) reports_[{p->task_id, p->robot}] = std::move(r);
    // The lead's robot is leased: the one that moves for the task. A helper only feeds it, and
    // holding it still would starve the lead (and stop the helper's own tasks).
    if (auto c = confirmed_.find({p->task_id, p->auction_id});
        c != confirmed_.end() && c->second.count(p->robot) != 0 && !p->lead.empty()) {
      reply = ProgressAckMessage{p->robot, id_, p->task_id, p->auction_id, p->seq, options_.holder_lease};
      fences_[p->task_id] = after(options_.holder_lease);
    } else if (stale_round(p->task_id, p->auction_id)) {
      reply = WithdrawMessage{p->task_id, id_, p->auction_id};
    }
    return true;
  }
  if (const auto* k = std::get_if<ProgressAckMessage>(&m)) {
    if (auto sent = report_sent_.find(k->seq); local_ != nullptr && sent != report_sent_.end() && k->lease > 0) {
      const double seconds = std::min(k->lease, kMaxHolderLease);
      const auto until =
          sent->second + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(seconds));
      Lease& lease = leases_[{k->task_id, k->auction_id}];
      if (until > lease.until) {
        lease.until = until;
        lease.seconds = seconds;
      }
    }
    return true;
  }
  return false;
}

// Called on a DDS thread (or, for our own messages, on the writing thread): never blocks.
void DdsMarket::receive(const AuctionMessage& m) {
  std::optional<ReleaseMessage> give_back;
  std::optional<AuctionMessage> reply;
  bool for_local = false;
  {
    MutexLock lock(mutex_);
    if (auto c = counts_.find(count_key(m)); c != counts_.end()) ++c->second;
    if (const auto* a = std::get_if<AnnounceMessage>(&m); a != nullptr && a->auctioneer != id_) {
      const auto now = SteadyClock::now();
      std::erase_if(open_rounds_, [&](const auto& r) { return r.second <= now; });
      open_rounds_[a->auction_id] = after(a->deadline + 1.0);
      if (unawarded_.size() < kUnawardedRounds) unawarded_.emplace(a->auction_id, after(2 * a->deadline + 1.0));
    } else if (const auto* w = std::get_if<AwardMessage>(&m)) {
      open_rounds_.erase(w->auction_id);
      unawarded_.erase(w->auction_id);
    }
    if (const std::string& to = recipient_of(m); !to.empty() && to != id_) {
      ++stats_.overheard;
      return;
    }
    if (book_report(m, reply)) {
      // a report, or its acknowledgement: booked
    } else if (auto key = collector_key(m)) {
      auto it = collectors_.find(*key);
      if (it == collectors_.end()) {
        ++stats_.stray;
        if (auto late = closed_.find(*key); late != closed_.end()) measure(late->second.first, late->second.second);
        if (const auto* o = std::get_if<OfferMessage>(&m); o != nullptr && o->offered) {
          ++stats_.late_offers_released;  // too late to be taken: its producer gives it back
          give_back = ReleaseMessage{o->producer, {}, o->task_id, o->instance};
        }
      } else if (it->second->answered.insert(sender_of(m)).second) {
        measure(it->second->kind, it->second->opened);
        it->second->answers.push_back(m);
        it->second->changed.notify_one();
      }
    } else if (local_ != nullptr) {
      if (const auto* a = std::get_if<AwardMessage>(&m)) closed_auctions_.insert(a->auction_id);
      for_local = true;
    }
  }
  if (for_local) {
    {
      MutexLock lock(queue_mutex_);
      serial_.push_back(m);
    }
    serial_changed_.notify_one();
  }
  // Sending from here would deliver our own message back into receive(): the pool does it.
  if (give_back) post([this, r = *give_back] { send(r); });
  if (reply) post([this, r = std::move(*reply)] { send(r); });
}

void DdsMarket::serial_loop() {
  auto last_expiry = SteadyClock::now();
  for (;;) {
    std::optional<AuctionMessage> m;
    {
      MutexLock lock(queue_mutex_);
      // Every few milliseconds while an alternative that won waits for its action (see
      // take_waiting_alternatives); otherwise tentative holds are expired every second.
      const auto poll = std::chrono::milliseconds(waiting_alternatives_.empty() ? 200 : 2);
      lock.wait_for(serial_changed_, poll, [&] {
        queue_mutex_.assert_held();
        return stopping_ || !serial_.empty();
      });
      if (stopping_) return;
      if (!serial_.empty()) {
        m = std::move(serial_.front());
        serial_.pop_front();
      }
    }
    if (m) handle(*m);
    if (!waiting_alternatives_.empty()) take_waiting_alternatives();
    if (SteadyClock::now() - last_expiry > std::chrono::seconds(1)) {
      last_expiry = SteadyClock::now();
      local_->expire_tentative(options_.hold_timeout, clock_());
      std::set<std::string> lapsed;
      {
        MutexLock lock(mutex_);
        std::erase_if(unawarded_, [&](const auto& r) { return r.second <= last_expiry && lapsed.insert(r.first).second; });
      }
      if (!lapsed.empty()) local_->expire_rounds(lapsed, clock_());
    }
  }
}

void DdsMarket::pool_loop() {
  for (;;) {
    std::function<void()> job;
    {
      MutexLock lock(queue_mutex_);
      lock.wait(requests_changed_, [&] {
        queue_mutex_.assert_held();
        return stopping_ || !requests_.empty();
      });
      if (stopping_) return;
      job = std::move(requests_.front());
      requests_.pop_front();
    }
    job();
  }
}

void DdsMarket::post(std::function<void()> job) {
  {
    MutexLock lock(queue_mutex_);
    requests_.push_back(std::move(job));
  }
  requests_changed_.notify_one();
}

std::optional<DdsMarket::Report> DdsMarket::latest_report(const std::string& robot) const {
  MutexLock lock(mutex_);
  auto it = latest_.find(robot);
  if (it == latest_.end()) return std::nullopt;
  return it->second;
}

double DdsMarket::report_silence(const std::string& robot, double floor) const {
  floor = std::max(floor, kReportSilence * pace());
  MutexLock lock(mutex_);
  auto it = report_gaps_.find(robot);
  return it == report_gaps_.end() ? floor : it->second.wait(floor, floor * options_.max_window_factor);
}

// The ratio over the last 2 to 4 s: the anchor moves on every 2 s.
double DdsMarket::pace() const {
  const auto wall = SteadyClock::now();
  const double mission = clock_();
  MutexLock lock(mutex_);
  if (pace_from_.wall == SteadyClock::time_point{}) pace_from_ = pace_to_ = {wall, mission};
  const double span = std::chrono::duration<double>(wall - pace_from_.wall).count();
  if (span >= 1.0) pace_ = std::clamp((mission - pace_from_.mission) / span, 0.0, 100.0);
  if (std::chrono::duration<double>(wall - pace_to_.wall).count() >= 2.0) {
    pace_from_ = pace_to_;
    pace_to_ = {wall, mission};
  }
  return std::max(pace_, 1.0);
}

std::optional<DdsMarket::Report> DdsMarket::report(const std::string& task_id, const std::string& robot) const {
  MutexLock lock(mutex_);
  auto it = reports_.find({task_id, robot});
  if (it == reports_.end()) return std::nullopt;
  return it->second;
}

Status DdsTaskObserver::check(const Bid& holder, Time t, double stale_after) {
  auto broken = [](std::string why) { return Status(Error(ErrorCode::kFailedPrecondition, std::move(why))); };
  const auto live = market_.live_robots();
  std::set<std::string> robots;
  for (const std::string& m : holder.coalition) robots.insert(robot_of(m));
  for (const std::string& r : robots) {
    if (live.count(r) == 0) return broken(r + " is gone (it left the domain)");
    // Reports on an earlier round's coalition say nothing about this one.
    if (auto rep = market_.report(holder.task_id, r); rep && rep->round == holder.round && !rep->failed.empty()) {
      std::string what = rep->failed.front();
      return broken(what + " failed");
    }
  }
  const std::string key = holder.task_id + "@" + holder.bidder + "@" + holder.round;
  const Seen first = first_seen_.try_emplace(key, Seen{t, SteadyClock::now()}).first->second;
  auto rep = market_.report(holder.task_id, holder.bidder);
  const bool heard = rep && rep->round == holder.round && rep->received >= first.mission;
  const double last = heard ? rep->received : first.mission;
  // Silent for that long in mission time and for kReportSilence of wall clock: the wall clock
  // is what the network's repairs take, whatever the simulator's pace (at its start, or after
  // the world stood still for an auction, a pace measured from the clock would be too low).
  const auto last_wall = heard ? rep->received_wall : first.wall;
  const double wall_silence = std::chrono::duration<double>(SteadyClock::now() - last_wall).count();
  if (t - last > market_.report_silence(holder.bidder, std::max(2.0, stale_after)) &&
      wall_silence > DdsMarket::kReportSilence) {
    first_seen_.erase(key);
    return broken(holder.bidder + " has not reported for " + std::to_string(static_cast<int>(t - last)) + " s");
  }
  return {};
}

Status DdsTaskObserver::intact(const Bid& holder, Time t, double stale_after) {
  Status s = check(holder, t, stale_after);
  market_.confirm_holding(holder, s.ok());
  return s;
}

bool DdsTaskObserver::fenced(const std::string& task_id) const { return market_.fenced(task_id); }

void DdsMarket::confirm_holding(const Bid& holder, bool intact) {
  if (options_.holder_lease <= 0) return;  // no leases
  MutexLock lock(mutex_);
  const std::pair<std::string, std::string> key{holder.task_id, holder.round};
  if (!intact) {
    confirmed_.erase(key);
    return;
  }
  std::set<std::string>& robots = confirmed_[key];
  robots.clear();
  for (const std::string& m : holder.coalition) robots.insert(robot_of(m));
  // A round this task no longer has: its holding is not confirmed any more.
  std::erase_if(confirmed_, [&](const auto& c) { return c.first.first == holder.task_id && c.first.second != holder.round; });
}

// Robot side: when it first offered itself for a (task, round), by bid or by offer; a holding
// awarded to it is leased from then (settle_lease), never from later than the auctioneer's fence.
void DdsMarket::note_answer(const AuctionMessage& m) {
  std::vector<std::pair<std::string, std::string>> keys;
  if (const auto* b = std::get_if<BidsMessage>(&m)) {
    for (const BidsMessage::Entry& e : b->answers) {
      if (e.answer == BidsMessage::Answer::kBid) keys.emplace_back(e.task_id, b->auction_id);
    }
  } else if (const auto* o = std::get_if<OfferMessage>(&m); o != nullptr && o->offered) {
    keys.emplace_back(o->task_id, o->auction_id);
  }
  if (keys.empty()) return;
  MutexLock lock(mutex_);
  const auto now = SteadyClock::now();
  std::erase_if(answered_, [&](const auto& a) { return now - a.second > std::chrono::seconds(120); });
  for (auto& k : keys) answered_.try_emplace(std::move(k), now);
}

// Robot side: the award of `task_id` in round `round` has this robot lead it: with a holder
// lease, the holding is good until the lease from the robot's answer lapses.
void DdsMarket::settle_lease(const std::string& task_id, const std::string& round, double lease) {
  if (lease <= 0) return;
  const double seconds = std::min(lease, kMaxHolderLease);
  MutexLock lock(mutex_);
  auto a = answered_.find({task_id, round});
  const auto from = a != answered_.end() ? a->second : SteadyClock::now();
  leases_.try_emplace({task_id, round},
                      Lease{from + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(seconds)),
                            seconds});
}

// A report on a round of a task whose holding here is another round's: a holder that missed
// its withdraw (cut off when it was sent) and holds the task still. Withdrawn again, at most
// once a second, so that it lets go once it hears us.
bool DdsMarket::stale_round(const std::string& task_id, const std::string& round) {
  if (options_.holder_lease <= 0 || task_id.empty()) return false;
  const bool superseded = std::any_of(confirmed_.begin(), confirmed_.end(), [&](const auto& c) {
    return c.first.first == task_id && c.first.second != round;
  });
  if (!superseded) return false;
  const auto now = SteadyClock::now();
  std::erase_if(rewithdrawn_, [&](const auto& w) { return now - w.second > std::chrono::seconds(30); });
  auto [it, fresh] = rewithdrawn_.try_emplace({task_id, round}, now);
  if (!fresh && now - it->second < std::chrono::seconds(1)) return false;
  it->second = now;
  return true;
}

// Until the last lease granted lapses; sooner when the withdrawn holding's lead robot sent,
// after its newest report on the holding, one that says the lead is no longer active: its
// reports come in the order it sent them (numbered), so it had let go (a robot that stopped
// says so in its last report). A lead that says nothing keeps the task fenced to the end.
bool DdsMarket::fenced(const std::string& task_id) const {
  MutexLock lock(mutex_);
  auto it = fences_.find(task_id);
  if (it == fences_.end() || SteadyClock::now() >= it->second) return false;
  auto w = withdrawn_.find(task_id);
  if (w == withdrawn_.end() || w->second.robot.empty()) return true;
  auto rep = latest_.find(w->second.robot);
  if (rep == latest_.end() || rep->second.seq <= w->second.seq) return true;
  const auto& active = rep->second.active;
  return std::find(active.begin(), active.end(), w->second.lead) != active.end();
}

std::optional<double> DdsTaskObserver::progress(const Bid& holder, Time) {
  auto rep = market_.report(holder.task_id, holder.bidder);
  if (!rep || rep->round != holder.round || rep->lead != holder.instance || rep->progress < 0) return std::nullopt;
  return rep->progress;
}

Parameters DdsTaskObserver::remaining(const Bid& holder, const TaskSpec& task) {
  auto rep = market_.report(holder.task_id, holder.bidder);
  if (!rep || rep->round != holder.round || rep->remaining_json.empty()) return task.params;
  auto p = params_from_json(rep->remaining_json);
  return p ? *p : task.params;
}

std::size_t DdsMarket::take_message_count(const std::string& task_id) {
  MutexLock lock(mutex_);
  auto it = counts_.find(task_id);
  if (it == counts_.end()) return 0;
  const std::size_t n = it->second;
  counts_.erase(it);
  return n;
}

std::shared_ptr<InputFeed> DdsMarket::feed(const ProducerOffer& producer) {
  if (queries_ == nullptr) return nullptr;
  return DdsFeed::open(*queries_, producer);
}

}  // namespace comutar
