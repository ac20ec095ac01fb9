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

// An input fed from another robot's output over the data plane: a connection made with the QoS
// the query "this type, from the last second, for as long as the task runs" implies.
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
    auto c = queries.connect(q, answer, std::move(events));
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
    for (std::size_t i = 0; i < std::max<std::size_t>(1, options_.workers); ++i) {
      threads_.emplace_back([this] { pool_loop(); });
    }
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
  queue_changed_.notify_all();
  answers_changed_.notify_all();
  for (auto& t : threads_) t.join();
}

double DdsMarket::window_at(int depth) const { return options_.bid_window * std::pow(0.5, depth); }

std::set<std::string> DdsMarket::live_robots() const {
  std::set<std::string> out;
  for (const RobotPresence& p : plane_.robots()) out.insert(p.robot_id);
  return out;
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

void DdsMarket::wait_for_readers(double window) const {
  const auto deadline = after(window);
  for (;;) {
    const auto live = live_robots();
    const std::size_t need = live.size() + (live.count(id_) != 0 ? 0 : 1);  // and our own reader
    if (plane_.auction_readers() >= need || SteadyClock::now() >= deadline) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void DdsMarket::send(AuctionMessage m) {
  m.sender = m.sender.empty() ? id_ : m.sender;
  Status s = plane_.send_auction(m);
  if (!s.ok()) spdlog::error("[{}] {}", id_, s.message());
}

// Called on a DDS thread (or, for our own messages, on the writing thread): never blocks.
void DdsMarket::receive(const AuctionMessage& m) {
  std::vector<AuctionMessage> to_send;
  bool for_local = false;
  {
    MutexLock lock(mutex_);
    if (auto c = counts_.find(m.task_id.empty() ? m.auction_id : m.task_id); c != counts_.end()) ++c->second;
    if (!m.recipient.empty() && m.recipient != id_) {
      ++stats_.overheard;
      return;
    }
    if (m.kind == "progress") {
      Report r{m.sender, m.instance, m.cost, m.params_json, m.members, clock_(), m.auction_id, m.active, m.window};
      latest_[m.sender] = r;
      if (!m.task_id.empty()) reports_[{m.task_id, m.sender}] = std::move(r);
      return;
    }
    const bool answer = m.kind == "bid" || m.kind == "refuse" || m.kind == "offer" || m.kind == "no_offer" ||
                        m.kind == "started" || m.kind == "answers";
    if (answer) {
      const std::string key = m.kind == "offer" || m.kind == "no_offer" ? m.request_id
                              : m.kind == "started"                    ? m.auction_id + "/award"
                                                                       : m.auction_id;
      auto it = collectors_.find(key);
      if (it == collectors_.end()) {
        ++stats_.stray;
        if (m.kind == "offer") {  // too late to be taken: its producer gives it back
          ++stats_.late_offers_released;
          AuctionMessage r;
          r.kind = "release";
          r.task_id = m.task_id;
          r.recipient = m.sender;
          r.instance = m.instance;
          to_send.push_back(std::move(r));
        }
      } else if (it->second->answered.insert(m.sender).second) {
        it->second->answers.push_back(m);
        answers_changed_.notify_all();
      }
    } else if (local_ != nullptr) {
      if (m.kind == "award") closed_auctions_.insert(m.auction_id);
      for_local = true;
    }
  }
  if (for_local) {
    {
      MutexLock lock(queue_mutex_);
      serial_.push_back(m);
    }
    queue_changed_.notify_all();
  }
  // Sending from here would deliver our own message back into receive(): the serial thread does it.
  for (auto& r : to_send) post([this, r] { send(r); });
}

void DdsMarket::serial_loop() {
  auto last_expiry = SteadyClock::now();
  for (;;) {
    std::optional<AuctionMessage> m;
    {
      MutexLock lock(queue_mutex_);
      lock.wait_for(queue_changed_, std::chrono::milliseconds(200), [&] {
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
    if (SteadyClock::now() - last_expiry > std::chrono::seconds(1)) {
      last_expiry = SteadyClock::now();
      local_->expire_tentative(options_.hold_timeout, clock_());
    }
  }
}

void DdsMarket::pool_loop() {
  for (;;) {
    std::function<void()> job;
    {
      MutexLock lock(queue_mutex_);
      lock.wait(queue_changed_, [&] {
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

void DdsMarket::announce_loop() {
  for (;;) {
    std::vector<AuctionMessage> batch;
    {
      MutexLock lock(queue_mutex_);
      lock.wait(queue_changed_, [&] {
        queue_mutex_.assert_held();
        return stopping_ || !announces_.empty();
      });
      if (stopping_) return;
      // Auctions announced together arrive within a millisecond or so of each other: gather them.
      const auto gather = std::chrono::microseconds(static_cast<long>(options_.gather * 1e6));
      if (gather.count() > 0) {
        lock.unlock();
        std::this_thread::sleep_for(gather);
        lock.lock();
      }
      batch.assign(std::make_move_iterator(announces_.begin()), std::make_move_iterator(announces_.end()));
      announces_.clear();
    }
    if (batch.size() > 1) {
      std::vector<std::pair<double, std::size_t>> order;
      for (std::size_t i = 0; i < batch.size(); ++i) {
        auto params = params_from_json(batch[i].params_json);
        std::optional<double> c;
        if (params) c = local_->estimate(TaskSpec{batch[i].task_id, batch[i].task_kind, std::move(*params)}, clock_());
        order.emplace_back(c.value_or(HUGE_VAL), i);
      }
      std::stable_sort(order.begin(), order.end());
      std::vector<AuctionMessage> ranked;
      for (const auto& [c, i] : order) ranked.push_back(std::move(batch[i]));
      batch = std::move(ranked);
    }
    for (const AuctionMessage& m : batch) {
      {
        MutexLock lock(mutex_);
        if (closed_auctions_.count(m.auction_id) != 0) continue;
      }
      if (m.entries.empty()) {
        answer_announce(m);
      } else {
        answer_round(m);
      }
    }
  }
}

void DdsMarket::post(std::function<void()> job) {
  {
    MutexLock lock(queue_mutex_);
    requests_.push_back(std::move(job));
  }
  queue_changed_.notify_all();
}

// The local robot's side, in arrival order. Settlements are carried out here; evaluations that
// wait on other robots go to the pool.
void DdsMarket::handle(const AuctionMessage& m) {
  if (m.kind == "announce") {
    if (std::find(m.excluded.begin(), m.excluded.end(), id_) != m.excluded.end()) return;  // not asked
    {
      MutexLock lock(mutex_);
      if (closed_auctions_.count(m.auction_id) != 0) return;  // already awarded: nothing to bid for
    }
    {
      MutexLock lock(queue_mutex_);
      announces_.push_back(m);
    }
    queue_changed_.notify_all();
  } else if (m.kind == "request") {
    if (m.sender == id_) return;  // our own request
    post([this, m] { answer_request(m); });
  } else if (m.kind == "release") {
    local_->release_task(m.instance.empty() ? m.task_id : m.task_id + "#" + m.instance, clock_());
  } else if (m.kind == "withdraw") {
    local_->release_task(m.task_id, clock_());
  } else if (m.kind == "award" && !m.entries.empty()) {
    settle_round(m);
  } else if (m.kind == "award") {
    std::optional<Bid> winner;
    if (!m.winner.empty()) winner = Bid{m.task_id, m.winner, m.instance, m.members, m.cost, m.auction_id};
    const auto failed = local_->settle(m.task_id, winner, clock_(), m.auction_id);
    bool member = false;
    for (const std::string& x : m.members) member = member || robot_of(x) == id_;
    if (member) {
      report_started(m.task_id, m.auction_id, m.winner + "/" + m.instance, failed);
      AuctionMessage s;
      s.kind = "started";
      s.auction_id = m.auction_id;
      s.task_id = m.task_id;
      s.recipient = m.sender;
      s.members = failed;
      send(std::move(s));
    }
  }
}

void DdsMarket::report_event(const std::string& line) {
  std::function<void(const std::string&)> cb;
  {
    MutexLock lock(mutex_);
    cb = on_event_;
  }
  if (cb) cb(line);
}

void DdsMarket::report_started(const std::string& task, const std::string& round, const std::string& lead,
                               const std::vector<std::string>& failed) {
  std::string line = "task " + task + " (" + round + "): in the coalition of " + lead +
                     (failed.empty() ? ", started" : ", could not start:");
  for (const auto& f : failed) line += " " + f;
  report_event(line);
}

void DdsMarket::settle_round(const AuctionMessage& m) {
  Market::Awards awards;
  for (const AuctionMessage::Entry& e : m.entries) {
    std::optional<Bid> winner;
    if (!e.bidder.empty()) winner = Bid{e.task_id, e.bidder, e.instance, e.members, e.cost, m.auction_id, e.held};
    awards.emplace_back(e.task_id, std::move(winner));
  }
  auto failed = local_->settle_round(awards, clock_(), m.auction_id);
  AuctionMessage s;
  s.kind = "started";
  s.auction_id = m.auction_id;
  s.recipient = m.sender;
  for (const auto& [task, winner] : awards) {
    if (!winner) continue;
    bool member = false;
    for (const std::string& x : winner->coalition) member = member || robot_of(x) == id_;
    if (!member) continue;
    AuctionMessage::Entry e;
    e.task_id = task;
    if (auto f = failed.find(task); f != failed.end()) e.members = f->second;
    report_started(task, m.auction_id, winner->bidder + "/" + winner->instance, e.members);
    s.entries.push_back(std::move(e));
  }
  if (!s.entries.empty()) send(std::move(s));
}

void DdsMarket::answer_round(const AuctionMessage& m) {
  AuctionMessage a;
  a.kind = "answers";
  a.auction_id = m.auction_id;
  a.recipient = m.sender;
  std::vector<TaskSpec> tasks;
  std::vector<std::size_t> index;  // entry of each task
  a.entries.resize(m.entries.size());
  for (std::size_t k = 0; k < m.entries.size(); ++k) {
    a.entries[k].task_id = m.entries[k].task_id;
    auto params = params_from_json(m.entries[k].params_json);
    if (!params) {
      MutexLock lock(mutex_);
      ++stats_.undecodable;
      a.entries[k].reason = params.error().message();
      continue;
    }
    tasks.push_back(TaskSpec{m.entries[k].task_id, m.entries[k].task_kind, std::move(*params)});
    index.push_back(k);
  }
  const auto answers = local_->bid_round(tasks, *this, clock_(), m.auction_id);
  bool closed = false;
  {
    MutexLock lock(mutex_);
    closed = closed_auctions_.count(m.auction_id) != 0;
  }
  if (closed) {  // awarded while we bid: give everything back
    Market::Awards none;
    for (const TaskSpec& task : tasks) none.emplace_back(task.id, std::nullopt);
    (void)local_->settle_round(none, clock_(), m.auction_id);
    return;
  }
  for (std::size_t i = 0; i < answers.size() && i < index.size(); ++i) {
    AuctionMessage::Entry& e = a.entries[index[i]];
    if (answers[i].bid) {
      e.instance = answers[i].bid->instance;
      e.cost = answers[i].bid->cost;
      e.members = answers[i].bid->coalition;
      e.held = answers[i].bid->held;
    } else {
      e.reason = answers[i].why;
    }
  }
  send(std::move(a));
}

void DdsMarket::answer_announce(const AuctionMessage& m) {
  AuctionMessage a;
  a.auction_id = m.auction_id;
  a.task_id = m.task_id;
  a.recipient = m.sender;
  auto params = params_from_json(m.params_json);
  if (!params) {
    {
      MutexLock lock(mutex_);
      ++stats_.undecodable;
    }
    a.kind = "refuse";
    a.reason = params.error().message();
    send(std::move(a));
    return;
  }
  const TaskSpec task{m.task_id, m.task_kind, std::move(*params)};
  auto bid = local_->bid(task, *this, clock_(), 0, m.auction_id);
  bool closed = false;
  {
    MutexLock lock(mutex_);
    closed = closed_auctions_.count(m.auction_id) != 0;
  }
  if (bid && closed) {  // awarded while we bid: nothing to hold it for
    local_->settle(m.task_id, std::nullopt, clock_(), m.auction_id);
    return;
  }
  if (bid) {
    a.kind = "bid";
    a.instance = bid->instance;
    a.cost = bid->cost;
    a.members = bid->coalition;
  } else {
    a.kind = "refuse";
    a.reason = bid.error().message();
  }
  send(std::move(a));
}

void DdsMarket::answer_request(const AuctionMessage& m) {
  AuctionMessage a;
  a.auction_id = m.auction_id;
  a.task_id = m.task_id;
  a.request_id = m.request_id;
  a.recipient = m.sender;
  auto o = local_->offer(m.type_name, m.from_action, m.task_id, *this, clock_(), m.depth, m.auction_id);
  if (o) {
    a.kind = "offer";
    a.instance = o->instance;
    a.port = o->port;
    a.type_name = o->type;
    a.topic = output_topic(id_, o->instance, o->port);
    a.cost = o->cost;
    a.members = o->coalition;
  } else {
    a.kind = "no_offer";
    a.reason = o.error().message();
  }
  send(std::move(a));
}

void DdsMarket::report_progress(Robot& robot, Time t) {
  if (local_ == nullptr) return;
  std::vector<std::string> active;
  for (const std::string& inst : robot.instances()) {
    if (auto st = robot.state(inst); st && *st == ActionState::kActive) active.push_back(inst);
  }
  const MotionReport& w = robot.last_motion();
  auto n = [](std::size_t k) { return static_cast<std::uint32_t>(k); };
  const std::vector<std::uint32_t> window{n(w.sampled), n(w.outside), n(w.blocked), n(w.refused), n(w.admissible)};
  const auto running = local_->running();
  if (running.empty()) {  // nothing to report on: still say what runs here
    AuctionMessage m;
    m.kind = "progress";
    m.cost = -1.0;
    m.active = active;
    m.window = window;
    send(std::move(m));
  }
  for (const AuctionParticipant::Running& r : running) {
    AuctionMessage m;
    m.kind = "progress";
    m.task_id = r.task.id;
    m.auction_id = r.round;
    m.instance = r.lead;
    m.cost = -1.0;
    m.active = active;
    m.window = window;
    if (!r.lead.empty()) {
      m.cost = robot.progress(r.lead);
      m.params_json = params_to_json(robot.remaining(r.lead, r.task));
    }
    std::set<std::string> chain;
    for (const std::string& inst : r.members) {
      for (const std::string& c : robot.chain_of(inst)) chain.insert(c);
    }
    for (const std::string& inst : chain) {
      (void)robot.fail_if_silent(inst, t, options_.stale_after);  // a halted sensor, as the embedded runtime sees it
      auto st = robot.state(inst);
      if (st && *st == ActionState::kFailed) m.members.push_back(id_ + "/" + inst + " (" + robot.last_error(inst) + ")");
    }
    send(std::move(m));
  }
}

std::optional<DdsMarket::Report> DdsMarket::latest_report(const std::string& robot) const {
  MutexLock lock(mutex_);
  auto it = latest_.find(robot);
  if (it == latest_.end()) return std::nullopt;
  return it->second;
}

std::optional<DdsMarket::Report> DdsMarket::report(const std::string& task_id, const std::string& robot) const {
  MutexLock lock(mutex_);
  auto it = reports_.find({task_id, robot});
  if (it == reports_.end()) return std::nullopt;
  return it->second;
}

Status DdsTaskObserver::intact(const Bid& holder, Time t, double stale_after) {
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
  const double first = first_seen_.try_emplace(key, t).first->second;
  auto rep = market_.report(holder.task_id, holder.bidder);
  const double last = rep && rep->round == holder.round && rep->received >= first ? rep->received : first;
  if (t - last > std::max(2.0, stale_after)) {
    first_seen_.erase(key);
    return broken(holder.bidder + " has not reported for " + std::to_string(static_cast<int>(t - last)) + " s");
  }
  return {};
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
