#include <algorithm>
#include <chrono>
#include <cmath>

#include "distributed/dds_market.hpp"
#include "model/format.hpp"
#include "model/names.hpp"

namespace comutar {

using SteadyClock = std::chrono::steady_clock;

// The robot's end of the market: announcements answered with bids, requests with offers,
// awards settled, progress reported. Runs only when the market has a local robot.

void DdsMarket::announce_loop() {
  for (;;) {
    std::vector<AnnounceMessage> batch;
    {
      MutexLock lock(queue_mutex_);
      lock.wait(announces_changed_, [&] {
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
    std::vector<std::optional<Bid>> quotes(batch.size());
    if (batch.size() > 1) quotes = rank_by_estimate(batch);
    if (!options_.alternatives) quotes.assign(batch.size(), std::nullopt);
    for (std::size_t k = 0; k < batch.size(); ++k) {
      const AnnounceMessage& m = batch[k];
      {
        MutexLock lock(mutex_);
        if (closed_auctions_.count(m.auction_id) != 0) continue;
      }
      if (m.round == RoundKind::kJoint) {
        answer_round(m);
      } else {
        answer_announce(m, quotes[k]);
      }
    }
  }
}

// Single-task announcements in the order of the local robot's own estimates (joint rounds
// last), with the quote of each made while its actions are all idle: the alternative it answers
// when an action it needs is held for a cheaper one by then.
std::vector<std::optional<Bid>> DdsMarket::rank_by_estimate(std::vector<AnnounceMessage>& batch) const {
  std::vector<std::pair<double, std::size_t>> order;
  std::vector<std::optional<Bid>> quotes(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    std::optional<double> c;
    if (batch[i].round == RoundKind::kSingleTask && batch[i].tasks.size() == 1) {
      const AnnounceMessage::Task& task = batch[i].tasks.front();
      if (auto params = params_from_json(task.params_json)) {
        const TaskSpec spec{task.task_id, task.task_kind, std::move(*params)};
        quotes[i] = local_->quote(spec, clock_());
        c = quotes[i] ? std::optional<double>(quotes[i]->cost) : local_->unadmitted_estimate(spec, clock_());
      }
    }
    order.emplace_back(c.value_or(HUGE_VAL), i);
  }
  std::stable_sort(order.begin(), order.end());
  std::vector<AnnounceMessage> ranked;
  std::vector<std::optional<Bid>> ranked_quotes;
  for (const auto& [c, i] : order) {
    ranked.push_back(std::move(batch[i]));
    ranked_quotes.push_back(std::move(quotes[i]));
  }
  batch = std::move(ranked);
  return ranked_quotes;
}

// The local robot's side, in arrival order. Settlements are carried out here; evaluations that
// wait on other robots go to the pool.
void DdsMarket::handle(const AuctionMessage& m) {
  if (const auto* a = std::get_if<AnnounceMessage>(&m)) {
    if (std::find(a->excluded.begin(), a->excluded.end(), id_) != a->excluded.end()) return;  // not asked
    {
      MutexLock lock(mutex_);
      if (closed_auctions_.count(a->auction_id) != 0) return;  // already awarded: nothing to bid for
    }
    {
      MutexLock lock(queue_mutex_);
      announces_.push_back(*a);
    }
    announces_changed_.notify_one();
  } else if (const auto* r = std::get_if<RequestMessage>(&m)) {
    if (r->requester == id_) return;  // our own request
    post([this, r = *r] { answer_request(r); });
  } else if (const auto* rel = std::get_if<ReleaseMessage>(&m)) {
    local_->release_task(rel->instance.empty() ? rel->task_id : rel->task_id + "#" + rel->instance, clock_());
  } else if (const auto* w = std::get_if<WithdrawMessage>(&m)) {
    const auto released = local_->release_task(w->task_id, clock_(), w->auction_id);
    if (!released.instances.empty()) {
      const std::string round = w->auction_id.empty() ? "" : " (" + w->auction_id + ")";
      report_event("task " + w->task_id + round + " withdrawn by " + w->auctioneer + ": released " + join_names(released.instances) +
                   "; the ledger holds " + std::to_string(released.holders_left) + " demand holder(s)");
    }
  } else if (const auto* award = std::get_if<AwardMessage>(&m)) {
    if (award->round == RoundKind::kJoint) {
      settle_round(*award);
    } else {
      settle_award(*award);
    }
  }
}

// Stops what the local robot runs for `r` and releases what it holds, saying why.
bool DdsMarket::let_go(const AuctionParticipant::Running& r, const std::string& why, Time t) {
  const auto released = local_->release_task(r.task.id, t, r.round);
  if (released.instances.empty()) return false;
  report_event("task " + r.task.id + " (" + r.round + "): let go, " + why + ": released " + join_names(released.instances));
  return true;
}

std::vector<std::string> DdsMarket::let_go_of_tasks(const std::string& why, Time t) {
  std::vector<std::string> let_go_of;
  if (local_ == nullptr) return let_go_of;
  for (const AuctionParticipant::Running& r : local_->running()) {
    if (let_go(r, why, t)) let_go_of.push_back(r.task.id);
  }
  return let_go_of;
}

// A lapsed lease holds the task still (its supervisor may be restarting, or the robot cut off
// from it); an acknowledgement renewing it lets it go on. Only a withdraw, or a pause past the
// liveliness lease, lets the task go: a supervisor that re-awards it withdraws it from here.
std::vector<std::string> DdsMarket::before_step(Time t) {
  {
    MutexLock lock(mutex_);
    last_reports_.stepped = t;  // what standstill_loop compares the clock with
  }
  return hold_lapsed_holdings();
}

std::vector<std::string> DdsMarket::hold_lapsed_holdings() {
  std::vector<std::string> held;
  if (local_ == nullptr) return held;
  {
    MutexLock lock(mutex_);
    if (leases_.empty()) return held;  // nothing leased: nothing to do on this tick
  }
  const auto running = local_->running();
  struct Change {
    AuctionParticipant::Running r;
    double seconds;
    bool hold;
  };
  std::vector<Change> changes;
  {
    MutexLock lock(mutex_);
    const auto now = SteadyClock::now();
    std::erase_if(leases_, [&](const auto& l) {
      return std::none_of(running.begin(), running.end(),
                          [&](const auto& r) { return r.task.id == l.first.first && r.round == l.first.second; });
    });
    for (const AuctionParticipant::Running& r : running) {
      auto it = leases_.find({r.task.id, r.round});
      if (it == leases_.end()) continue;  // not leased
      Lease& lease = it->second;
      const bool lapsed = now > lease.until;
      if (lapsed != lease.lapsed) changes.push_back({r, lease.seconds, lapsed});
      lease.lapsed = lapsed;
      if (lapsed) held.push_back(r.task.id);
    }
  }
  for (const Change& c : changes) {
    if (!local_->hold_still(c.r.task.id, c.r.round, c.hold)) continue;
    report_event("task " + c.r.task.id + " (" + c.r.round + "): " +
                 (c.hold ? "held still, the auctioneer has not acknowledged its reports for " + format_number(c.seconds) +
                               " s, its lease (cut off from it, or is it restarting?)"
                         : "goes on, its reports are acknowledged again"));
  }
  return held;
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

bool DdsMarket::in_coalition(const std::vector<std::string>& members) const {
  return std::any_of(members.begin(), members.end(), [&](const std::string& x) { return robot_of(x) == id_; });
}

void DdsMarket::settle_award(const AwardMessage& m) {
  if (m.awards.empty()) return;
  const AwardMessage::Entry& e = m.awards.front();
  if (e.bidder == id_ && !e.held) {  // an alternative of ours: its action may still be held for another task
    waiting_alternatives_.push_back({m, after(options_.award_window / 2)});
    take_waiting_alternatives();
    return;
  }
  std::optional<Bid> winner;
  if (!e.bidder.empty()) winner = Bid{e.task_id, e.bidder, e.instance, e.members, e.cost, m.auction_id};
  confirm_award(m, local_->settle(e.task_id, winner, clock_(), m.auction_id));
}

// An alternative that won is taken once its action is no longer held for a task bid for
// before (that round is settled, either way), or at its deadline, when it says it could not.
void DdsMarket::take_waiting_alternatives() {
  const auto now = SteadyClock::now();
  std::vector<AwardMessage> due;
  std::erase_if(waiting_alternatives_, [&](const WaitingAlternative& w) {
    if (now < w.until && local_->held_tentatively(w.award.awards.front().instance)) return false;
    due.push_back(w.award);
    return true;
  });
  for (const AwardMessage& m : due) {
    const AwardMessage::Entry& e = m.awards.front();
    const Bid won{e.task_id, e.bidder, e.instance, e.members, e.cost, m.auction_id, false};
    confirm_award(m, local_->take_alternative(e.task_id, won, clock_(), m.auction_id));
  }
}

// Says the single-task award `m` started here, or which of its members here could not.
void DdsMarket::confirm_award(const AwardMessage& m, std::vector<std::string> failed) {
  const AwardMessage::Entry& e = m.awards.front();
  if (!in_coalition(e.members)) return;
  if (e.bidder == id_) settle_lease(e.task_id, m.auction_id, m.holder_lease);
  report_started(e.task_id, m.auction_id, e.bidder + "/" + e.instance, failed);
  send(StartedMessage{m.auctioneer, {}, m.auction_id, RoundKind::kSingleTask, {{e.task_id, std::move(failed)}}});
}

void DdsMarket::settle_round(const AwardMessage& m) {
  Market::Awards awards;
  for (const AwardMessage::Entry& e : m.awards) {
    std::optional<Bid> winner;
    if (!e.bidder.empty()) winner = Bid{e.task_id, e.bidder, e.instance, e.members, e.cost, m.auction_id, e.held};
    awards.emplace_back(e.task_id, std::move(winner));
  }
  auto failed = local_->settle_round(awards, clock_(), m.auction_id);
  StartedMessage s{m.auctioneer, {}, m.auction_id, RoundKind::kJoint, {}};
  for (const auto& [task, winner] : awards) {
    if (!winner || !in_coalition(winner->coalition)) continue;
    if (winner->bidder == id_) settle_lease(task, m.auction_id, m.holder_lease);
    StartedMessage::Task t{task, {}};
    if (auto f = failed.find(task); f != failed.end()) t.failed = f->second;
    report_started(task, m.auction_id, winner->bidder + "/" + winner->instance, t.failed);
    s.tasks.push_back(std::move(t));
  }
  if (!s.tasks.empty()) send(std::move(s));
}

bool DdsMarket::closed(const std::string& auction_id) const {
  MutexLock lock(mutex_);
  return closed_auctions_.count(auction_id) != 0;
}

void DdsMarket::answer_round(const AnnounceMessage& m) {
  BidsMessage a{m.auctioneer, {}, m.auction_id, RoundKind::kJoint, {}};
  std::vector<TaskSpec> tasks;
  std::vector<std::size_t> index;  // answer of each task
  a.answers.resize(m.tasks.size());
  for (std::size_t k = 0; k < m.tasks.size(); ++k) {
    a.answers[k].task_id = m.tasks[k].task_id;
    auto params = params_from_json(m.tasks[k].params_json);
    if (!params) {
      MutexLock lock(mutex_);
      ++stats_.undecodable;
      a.answers[k].reason = params.error().message();
      continue;
    }
    tasks.push_back(TaskSpec{m.tasks[k].task_id, m.tasks[k].task_kind, std::move(*params)});
    index.push_back(k);
  }
  const auto answers = local_->bid_round(tasks, *this, clock_(), m.auction_id);
  if (closed(m.auction_id)) {  // awarded while we bid: give everything back
    Market::Awards none;
    for (const TaskSpec& task : tasks) none.emplace_back(task.id, std::nullopt);
    (void)local_->settle_round(none, clock_(), m.auction_id);
    return;
  }
  for (std::size_t i = 0; i < answers.size() && i < index.size(); ++i) {
    BidsMessage::Entry& e = a.answers[index[i]];
    if (answers[i].bid) {
      e.answer = BidsMessage::Answer::kBid;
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

void DdsMarket::answer_announce(const AnnounceMessage& m, const std::optional<Bid>& quoted) {
  if (m.tasks.size() != 1) {  // a single-task round names one task: nothing to answer
    MutexLock lock(mutex_);
    ++stats_.undecodable;
    return;
  }
  const AnnounceMessage::Task& announced = m.tasks.front();
  BidsMessage a{m.auctioneer, {}, m.auction_id, RoundKind::kSingleTask, {{}}};
  BidsMessage::Entry& e = a.answers.front();
  e.task_id = announced.task_id;
  auto params = params_from_json(announced.params_json);
  if (!params) {
    {
      MutexLock lock(mutex_);
      ++stats_.undecodable;
    }
    e.reason = params.error().message();
    send(std::move(a));
    return;
  }
  const TaskSpec task{announced.task_id, announced.task_kind, std::move(*params)};
  auto bid = local_->bid_or_alternative(task, *this, clock_(), m.auction_id, quoted);
  if (bid && closed(m.auction_id)) {  // awarded while we bid: nothing to hold it for
    local_->settle(task.id, std::nullopt, clock_(), m.auction_id);
    return;
  }
  if (bid) {
    e.answer = BidsMessage::Answer::kBid;
    e.instance = bid->instance;
    e.cost = bid->cost;
    e.members = bid->coalition;
    e.held = bid->held;
  } else {
    e.reason = bid.error().message();
  }
  send(std::move(a));
}

void DdsMarket::answer_request(const RequestMessage& m) {
  OfferMessage a;
  a.recipient = m.requester;
  a.request_id = m.request_id;
  a.auction_id = m.auction_id;
  a.task_id = m.task_id;
  auto o = local_->offer(m.type_name, m.from_action, m.task_id, *this, clock_(), m.depth, m.auction_id);
  if (o) {
    a.offered = true;
    a.instance = o->instance;
    a.port = o->port;
    a.type_name = o->type;
    a.topic = output_topic(id_, o->instance, o->port);
    a.cost = o->cost;
    a.members = o->coalition;
  } else {
    a.reason = o.error().message();
  }
  send(std::move(a));
}

void DdsMarket::report_progress(Robot& robot, Time t) {
  if (local_ == nullptr) return;
  ProgressMessage base;
  for (const std::string& inst : robot.instances()) {
    if (auto st = robot.state(inst); st && *st == ActionState::kActive) base.active.push_back(inst);
  }
  const MotionReport& w = robot.last_motion();
  auto n = [](std::size_t k) { return static_cast<std::uint32_t>(k); };
  base.window = {n(w.sampled), n(w.outside), n(w.blocked), n(w.refused), n(w.admissible)};
  base.motion = {n(robot.stall_log().size()), w.stopped_because, w.still_for, w.still_because};
  // A silence is judged against at least kNetworkSilence of wall-clock time (see pace()).
  const double network = kNetworkSilence * pace();
  const auto running = local_->running();
  std::vector<ProgressMessage> reports;
  if (running.empty()) reports.push_back(base);  // nothing to report on: still say what runs here
  for (const AuctionParticipant::Running& r : running) {
    ProgressMessage m = base;
    m.task_id = r.task.id;
    m.auction_id = r.round;
    m.lead = r.lead;
    if (!r.lead.empty()) {
      m.progress = robot.progress(r.lead);
      m.remaining_json = params_to_json(robot.remaining(r.lead, r.task));
    }
    std::set<std::string> chain;
    for (const std::string& inst : r.members) {
      for (const std::string& c : robot.chain_of(inst)) chain.insert(c);
    }
    for (const std::string& inst : chain) {
      // a halted sensor, as the embedded runtime sees it
      (void)robot.fail_if_silent(inst, t, std::max(options_.stale_after, network),
                                 std::max(options_.first_output, kFirstOutputSilence * pace()));
      auto st = robot.state(inst);
      if (st && *st == ActionState::kFailed) m.failed.push_back(id_ + "/" + inst + " (" + robot.last_error(inst) + ")");
    }
    reports.push_back(std::move(m));
  }
  send_reports(std::move(reports), t);
}

// Numbered (each acknowledgement names the report it answers), sent, and kept for
// standstill_loop.
void DdsMarket::send_reports(std::vector<ProgressMessage> reports, Time t) {
  {
    MutexLock lock(mutex_);
    const auto now = SteadyClock::now();
    for (ProgressMessage& m : reports) {
      m.seq = ++report_seq_;
      report_sent_[m.seq] = now;
    }
    std::erase_if(report_sent_, [&](const auto& s) { return now - s.second > std::chrono::seconds(10); });
    last_reports_.reports = reports;
    last_reports_.t = t;
    last_reports_.sent = now;
  }
  for (ProgressMessage& m : reports) send(std::move(m));
}

// While the simulator's world stands still (its clock does not move: an auction round is open
// there), the robot does not step, so it would not report, its holder leases would lapse, and
// it would stand held still when the world moves again until an acknowledgement came. Its last
// reports are still true then: they are sent again every half second of wall clock. A robot
// whose clock moves on but whose loop does not step (stuck) is not covered for: its reports
// stop, as they should.
void DdsMarket::standstill_loop() {
  for (;;) {
    {
      MutexLock lock(queue_mutex_);
      lock.wait_until(stop_changed_, SteadyClock::now() + std::chrono::milliseconds(100));
      if (stopping_) return;
    }
    std::vector<ProgressMessage> again;
    Time t = 0.0, stepped = 0.0;
    {
      MutexLock lock(mutex_);
      if (last_reports_.reports.empty() || SteadyClock::now() - last_reports_.sent < std::chrono::milliseconds(500)) continue;
      again = last_reports_.reports;
      t = last_reports_.t;
      stepped = last_reports_.stepped;
    }
    if (clock_() > stepped + 1e-9) continue;  // the world moves: the loop's own reports are due
    send_reports(std::move(again), t);
  }
}

}  // namespace comutar
