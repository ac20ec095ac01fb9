#include "distributed/dds_market.hpp"
#include "model/format.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include <spdlog/spdlog.h>

namespace comutar {

// The auctioneer's end of the market: announcements, awards and coalition requests, and the
// answers they collect.

using SteadyClock = std::chrono::steady_clock;

std::shared_ptr<DdsMarket::Collector> DdsMarket::open(const std::string& key, Exchange kind) {
  auto c = std::make_shared<Collector>();
  c->kind = kind;
  c->opened = SteadyClock::now();
  MutexLock lock(mutex_);
  collectors_[key] = c;
  return c;
}

std::vector<AuctionMessage> DdsMarket::wait(const std::string& key, const std::shared_ptr<Collector>& c, double window,
                                            const Expected& expected) {
  const auto deadline = after(window);
  MutexLock lock(mutex_);
  while (SteadyClock::now() < deadline) {
    lock.unlock();
    const std::set<std::string> want = expected();  // robots that leave meanwhile are not waited for
    lock.lock();
    if (std::all_of(want.begin(), want.end(), [&](const std::string& r) { return c->answered.count(r) != 0; })) break;
    // Woken by every answer; presence is polled, since robots may leave without a word.
    lock.wait_until(c->changed, std::min(deadline, SteadyClock::now() + std::chrono::milliseconds(20)));
  }
  collectors_.erase(key);
  const auto now = SteadyClock::now();
  std::erase_if(closed_, [&](const auto& e) { return now - e.second.second > std::chrono::seconds(30); });
  closed_[key] = {c->kind, c->opened};
  return c->answers;
}

std::vector<std::string> DdsMarket::silent(const Collector& c, const std::set<std::string>& excluded) const {
  std::vector<std::string> out;
  for (const std::string& r : live_robots()) {
    if (excluded.count(r) == 0 && c.answered.count(r) == 0) out.push_back(r);
  }
  return out;
}

std::string DdsMarket::no_answer(double window) {
  return "no answer within " + format_fixed(window, 1) + " s";
}

double DdsMarket::learnt_window(Exchange kind, double floor) const {
  MutexLock lock(mutex_);
  return response_[static_cast<std::size_t>(kind)].wait(floor, floor * options_.max_window_factor);
}

void DdsMarket::measure(Exchange kind, SteadyClock::time_point opened) {
  response_[static_cast<std::size_t>(kind)].observe(std::chrono::duration<double>(SteadyClock::now() - opened).count());
}

double DdsMarket::bid_window() const { return learnt_window(Exchange::kBids, options_.bid_window); }
double DdsMarket::award_window() const { return learnt_window(Exchange::kStarts, options_.award_window); }

std::vector<AuctionMessage> DdsMarket::announce_and_wait(AnnounceMessage announce, const std::shared_ptr<Collector>& c,
                                                         const std::set<std::string>& excluded) {
  const std::string key = announce.auction_id;
  const double window = announce.deadline;
  // Up to the longest window: under packet loss a robot's presence can be heard seconds before
  // its auction endpoints are matched, and an announcement sent before then never reaches it.
  wait_for_peers(AuctionTopic::kAnnounce, AuctionTopic::kBids, options_.bid_window * options_.max_window_factor);
  c->opened = SteadyClock::now();
  send(std::move(announce));
  auto answers = wait(key, c, window, [&] { return waited_for(excluded); });
  note_silence(*c, excluded);
  return answers;
}

std::set<std::string> DdsMarket::waited_for(const std::set<std::string>& excluded) const {
  auto live = live_robots();
  for (const auto& e : excluded) live.erase(e);
  if (options_.silent_rounds == 0) return live;
  MutexLock lock(mutex_);
  for (const auto& [robot, rounds] : silent_for_) {
    if (rounds < options_.silent_rounds) continue;
    // This is its k-th round since it went silent. It is waited for again in the 2nd, 4th, 8th,
    // ... 64th, then every 64th: a robot merely slow gets back in, and one that never answers
    // costs a window in a few rounds only.
    const unsigned k = rounds - options_.silent_rounds + 1;
    const bool waited = k > 1 && ((k & (k - 1)) == 0 || k % 64 == 0);
    if (!waited) live.erase(robot);
  }
  return live;
}

void DdsMarket::note_silence(const Collector& c, const std::set<std::string>& excluded) {
  if (options_.silent_rounds == 0) return;
  const std::vector<std::string> quiet = silent(c, excluded);  // live, asked, and no answer
  const auto live = live_robots();
  MutexLock lock(mutex_);
  for (auto it = silent_for_.begin(); it != silent_for_.end();) {
    const bool gone = live.count(it->first) == 0, answered = c.answered.count(it->first) != 0;
    if (answered && it->second >= options_.silent_rounds) {
      spdlog::info("[{}] {} answers again: rounds wait for it", id_, it->first);
    }
    it = gone || answered ? silent_for_.erase(it) : std::next(it);
  }
  for (const std::string& r : quiet) {
    if (++silent_for_[r] == options_.silent_rounds) {
      spdlog::warn("[{}] {} let {} rounds in a row close without an answer: rounds no longer wait for it (an answer "
                   "it sends while one is open still counts)",
                   id_, r, options_.silent_rounds);
    }
  }
}

std::vector<AuctionMessage> DdsMarket::award_and_wait(AwardMessage award, const std::set<std::string>& robots) {
  const std::string key = award.auction_id + "/award";
  // A robot that bid has its bid writer matched, not yet perhaps its start report's (each
  // topic is discovered on its own), nor perhaps its presence heard (a dispatcher just
  // started): a start report sent before would be lost, or not waited for, and the award
  // voided though the robot started. A robot not present after a second is taken as gone.
  const auto sent = SteadyClock::now();
  const auto matched_by = after(options_.award_window * options_.max_window_factor);
  auto waiting = [&] {
    const auto live = live_robots();
    const bool grace = SteadyClock::now() - sent < std::chrono::seconds(1);
    return std::any_of(robots.begin(), robots.end(), [&](const std::string& r) {
      return live.count(r) != 0 ? !plane_.auction_matched(r) : grace;
    });
  };
  while (SteadyClock::now() < matched_by && waiting()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  award.holder_lease = options_.holder_lease;
  if (options_.holder_lease > 0) {  // the winners' leases run from before this award: fenced meanwhile
    MutexLock lock(mutex_);
    for (const AwardMessage::Entry& e : award.awards) {
      if (e.bidder.empty()) continue;
      fences_[e.task_id] = after(options_.holder_lease);
      withdrawn_.erase(e.task_id);
    }
  }
  auto c = open(key, Exchange::kStarts);
  send(std::move(award));
  return wait(key, c, award_window(), [&] {
    std::set<std::string> want;
    const auto live = live_robots();
    for (const auto& r : robots) {
      if (live.count(r) != 0) want.insert(r);  // a dead member will not answer: do not wait for it
    }
    return want;
  });
}

std::vector<ProducerOffer> DdsMarket::request_offers(const OfferRequest& r, Time) {
  std::string request_id;
  {
    MutexLock lock(mutex_);
    request_id = id_ + "/q" + options_.round_prefix + std::to_string(next_++);
  }
  auto c = open(request_id, Exchange::kOffers);
  const double window = window_at(r.depth);
  wait_for_peers(AuctionTopic::kRequest, AuctionTopic::kOffer, window / 2);
  c->opened = SteadyClock::now();
  send(RequestMessage{request_id, {}, r.round, r.task_id, r.depth, window, r.type, r.from_action});
  const std::string asker = r.asker;
  auto answers = wait(request_id, c, window, [&] {
    auto live = live_robots();
    live.erase(asker);
    return live;
  });
  std::vector<ProducerOffer> out;
  for (const AuctionMessage& m : answers) {
    const auto* o = std::get_if<OfferMessage>(&m);
    if (o == nullptr || !o->offered) continue;
    out.push_back({o->producer, o->instance, o->port, o->type_name.empty() ? r.type : o->type_name, o->members, o->cost});
  }
  return out;
}

void DdsMarket::release_offer(const std::string& task_id, const ProducerOffer& o, Time) {
  send(ReleaseMessage{o.robot, {}, task_id, o.instance});
}

std::vector<BidAnswer> DdsMarket::collect_bids(const TaskSpec& task, Time, const std::set<std::string>& excluded) {
  std::string auction_id;
  {
    MutexLock lock(mutex_);
    auction_id = id_ + "/" + options_.round_prefix + std::to_string(next_++);
    auction_of_[task.id] = auction_id;
    counts_.try_emplace(task.id, 0);
  }
  auto c = open(auction_id, Exchange::kBids);
  const double window = bid_window();
  AnnounceMessage m{auction_id, {}, RoundKind::kSingleTask, window,
                    std::vector<std::string>(excluded.begin(), excluded.end()),
                    {{task.id, task.kind, params_to_json(task.params)}}};
  auto answers = announce_and_wait(std::move(m), c, excluded);
  std::vector<BidAnswer> out;
  for (const AuctionMessage& message : answers) {
    const auto* a = std::get_if<BidsMessage>(&message);
    if (a == nullptr) continue;
    if (a->round != RoundKind::kSingleTask || a->answers.size() != 1) {
      out.push_back({a->bidder, std::nullopt, "its answer is not one bid or refusal"});
      continue;
    }
    const BidsMessage::Entry& e = a->answers.front();
    BidAnswer b{a->bidder, std::nullopt, e.reason};
    if (e.answer == BidsMessage::Answer::kBid) b.bid = Bid{e.task_id, a->bidder, e.instance, e.members, e.cost, a->auction_id, e.held};
    out.push_back(std::move(b));
  }
  for (const std::string& r : silent(*c, excluded)) out.push_back({r, std::nullopt, no_answer(window)});
  return out;
}

namespace {

AwardMessage::Entry award_entry(const std::string& task_id, const std::optional<Bid>& winner) {
  AwardMessage::Entry e{task_id, {}, {}, 0.0, {}, true};
  if (winner) {
    e.bidder = winner->bidder;
    e.instance = winner->instance;
    e.cost = winner->cost;
    e.members = winner->coalition;
    e.held = winner->held;
  }
  return e;
}

}  // namespace

std::vector<std::string> DdsMarket::award(const std::string& task_id, const std::optional<Bid>& winner, Time) {
  std::string auction_id;
  {
    MutexLock lock(mutex_);
    auction_id = auction_of_[task_id];
    auction_of_.erase(task_id);
  }
  if (auction_id.empty() && winner) auction_id = winner->round;  // a holding confirmed, not bid for here
  AwardMessage m{auction_id, {}, RoundKind::kSingleTask, {award_entry(task_id, winner)}};
  if (!winner) {
    send(std::move(m));
    return {};
  }
  std::set<std::string> robots;
  for (const std::string& x : winner->coalition) robots.insert(robot_of(x));
  const auto answers = award_and_wait(std::move(m), robots);
  std::vector<std::string> failed;
  std::set<std::string> confirmed;
  for (const AuctionMessage& message : answers) {
    const auto* s = std::get_if<StartedMessage>(&message);
    if (s == nullptr) continue;
    confirmed.insert(s->robot);
    for (const StartedMessage::Task& t : s->tasks) failed.insert(failed.end(), t.failed.begin(), t.failed.end());
  }
  for (const std::string& x : winner->coalition) {
    if (confirmed.count(robot_of(x)) == 0) failed.push_back(x + " (no answer: its robot is gone)");
  }
  return failed;
}

Market::RoundAnswers DdsMarket::collect_round(const std::vector<TaskSpec>& tasks, Time,
                                             const std::set<std::string>& excluded) {
  RoundAnswers out;
  {
    MutexLock lock(mutex_);
    out.round = id_ + "/" + options_.round_prefix + std::to_string(next_++);
    counts_.try_emplace(out.round, 0);
  }
  auto c = open(out.round, Exchange::kBids);
  const double window = bid_window();
  AnnounceMessage m{out.round, {}, RoundKind::kJoint, window,
                    std::vector<std::string>(excluded.begin(), excluded.end()), {}};
  std::map<std::string, std::size_t> index;
  for (const TaskSpec& task : tasks) {
    index[task.id] = m.tasks.size();
    m.tasks.push_back({task.id, task.kind, params_to_json(task.params)});
  }
  auto answers = announce_and_wait(std::move(m), c, excluded);
  out.tasks.resize(tasks.size());
  for (const AuctionMessage& message : answers) {
    const auto* a = std::get_if<BidsMessage>(&message);
    if (a == nullptr || a->round != RoundKind::kJoint) continue;
    std::set<std::size_t> answered;
    for (const BidsMessage::Entry& e : a->answers) {
      auto it = index.find(e.task_id);
      if (it == index.end() || !answered.insert(it->second).second) continue;  // not of this round, or said twice
      BidAnswer b{a->bidder, std::nullopt, e.reason};
      if (e.answer == BidsMessage::Answer::kBid) {
        b.bid = Bid{e.task_id, a->bidder, e.instance, e.members, e.cost, out.round, e.held};
      }
      out.tasks[it->second].push_back(std::move(b));
    }
    for (std::size_t k = 0; k < tasks.size(); ++k) {
      if (answered.count(k) == 0) out.tasks[k].push_back({a->bidder, std::nullopt, "its answer did not mention the task"});
    }
  }
  for (const std::string& r : silent(*c, excluded)) {
    for (auto& task : out.tasks) task.push_back({r, std::nullopt, no_answer(window)});
  }
  return out;
}

std::map<std::string, std::vector<std::string>> DdsMarket::award_round(const std::string& round, const Awards& awards,
                                                                       Time) {
  AwardMessage m{round, {}, RoundKind::kJoint, {}};
  std::set<std::string> robots;  // of every coalition
  for (const auto& [task, winner] : awards) {
    m.awards.push_back(award_entry(task, winner));
    if (winner) {
      for (const std::string& x : winner->coalition) robots.insert(robot_of(x));
    }
  }
  const auto answers = award_and_wait(std::move(m), robots);
  std::map<std::string, std::vector<std::string>> failed;
  std::set<std::pair<std::string, std::string>> confirmed;  // (robot, task)
  for (const AuctionMessage& message : answers) {
    const auto* s = std::get_if<StartedMessage>(&message);
    if (s == nullptr) continue;
    for (const StartedMessage::Task& t : s->tasks) {
      confirmed.insert({s->robot, t.task_id});
      failed[t.task_id].insert(failed[t.task_id].end(), t.failed.begin(), t.failed.end());
    }
  }
  for (const auto& [task, winner] : awards) {
    if (!winner) continue;
    for (const std::string& x : winner->coalition) {
      if (confirmed.count({robot_of(x), task}) == 0) failed[task].push_back(x + " (no answer: its robot is gone)");
    }
  }
  return failed;
}

// Withdrawn: the holding's reports are acknowledged no more, so its lease lapses by the fence,
// unless its lead's robot says sooner that it let go (fenced).
void DdsMarket::release_task(const std::string& task_id, Time, const std::string& round) {
  {
    MutexLock lock(mutex_);
    std::erase_if(confirmed_, [&](const auto& c) { return c.first.first == task_id && (round.empty() || c.first.second == round); });
    Withdrawn w;
    for (const auto& [key, rep] : reports_) {
      if (key.first == task_id && !rep.lead.empty() && (round.empty() || rep.round == round)) w = {key.second, rep.lead, rep.seq};
    }
    withdrawn_[task_id] = std::move(w);
  }
  send(WithdrawMessage{task_id, {}, round});
}

}  // namespace comutar
