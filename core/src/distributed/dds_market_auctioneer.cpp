#include "distributed/dds_market.hpp"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

namespace comutar {

// The auctioneer's end of the market: announcements, awards and coalition requests, and the
// answers they collect.

using SteadyClock = std::chrono::steady_clock;

std::shared_ptr<DdsMarket::Collector> DdsMarket::open(const std::string& key) {
  auto c = std::make_shared<Collector>();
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
    lock.wait_until(answers_changed_, std::min(deadline, SteadyClock::now() + std::chrono::milliseconds(20)));
  }
  collectors_.erase(key);
  return c->answers;
}

std::vector<std::string> DdsMarket::silent(const Collector& c, const std::set<std::string>& excluded) const {
  std::vector<std::string> out;
  for (const std::string& r : live_robots()) {
    if (excluded.count(r) == 0 && c.answered.count(r) == 0) out.push_back(r);
  }
  return out;
}

std::string DdsMarket::no_answer() const { return "no answer within " + std::to_string(options_.bid_window) + " s"; }

std::vector<AuctionMessage> DdsMarket::announce_and_wait(AuctionMessage announce, const std::shared_ptr<Collector>& c,
                                                         const std::set<std::string>& excluded) {
  const std::string key = announce.auction_id;
  wait_for_readers(options_.bid_window / 2);
  send(std::move(announce));
  return wait(key, c, options_.bid_window, [&] {
    auto live = live_robots();
    for (const auto& e : excluded) live.erase(e);
    return live;
  });
}

std::vector<AuctionMessage> DdsMarket::award_and_wait(AuctionMessage award, const std::set<std::string>& robots) {
  const std::string key = award.auction_id + "/award";
  auto c = open(key);
  send(std::move(award));
  return wait(key, c, options_.award_window, [&] {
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
  std::string auction_id;
  {
    MutexLock lock(mutex_);
    request_id = id_ + "/q" + std::to_string(next_++);
  }
  auto c = open(request_id);
  AuctionMessage m;
  m.kind = "request";
  m.auction_id = r.round;
  m.task_id = r.task_id;
  m.request_id = request_id;
  m.depth = r.depth;
  m.deadline = window_at(r.depth);
  m.type_name = r.type;
  m.from_action = r.from_action;
  wait_for_readers(m.deadline / 2);
  send(m);
  const std::string asker = r.asker;
  auto answers = wait(request_id, c, m.deadline, [&] {
    auto live = live_robots();
    live.erase(asker);
    return live;
  });
  std::vector<ProducerOffer> out;
  for (const AuctionMessage& a : answers) {
    if (a.kind != "offer") continue;
    out.push_back({a.sender, a.instance, a.port, a.type_name.empty() ? r.type : a.type_name, a.members, a.cost});
  }
  return out;
}

void DdsMarket::release_offer(const std::string& task_id, const ProducerOffer& o, Time) {
  AuctionMessage m;
  m.kind = "release";
  m.task_id = task_id;
  m.recipient = o.robot;
  m.instance = o.instance;
  send(std::move(m));
}

std::vector<BidAnswer> DdsMarket::collect_bids(const TaskSpec& task, Time, const std::set<std::string>& excluded) {
  std::string auction_id;
  {
    MutexLock lock(mutex_);
    auction_id = id_ + "/" + std::to_string(next_++);
    auction_of_[task.id] = auction_id;
    counts_.try_emplace(task.id, 0);
  }
  auto c = open(auction_id);
  AuctionMessage m;
  m.kind = "announce";
  m.auction_id = auction_id;
  m.task_id = task.id;
  m.deadline = options_.bid_window;
  m.task_kind = task.kind;
  m.params_json = params_to_json(task.params);
  m.excluded.assign(excluded.begin(), excluded.end());
  auto answers = announce_and_wait(std::move(m), c, excluded);
  std::vector<BidAnswer> out;
  for (const AuctionMessage& a : answers) {
    BidAnswer b{a.sender, std::nullopt, a.reason};
    if (a.kind == "bid") b.bid = Bid{a.task_id, a.sender, a.instance, a.members, a.cost, a.auction_id};
    out.push_back(std::move(b));
  }
  for (const std::string& r : silent(*c, excluded)) out.push_back({r, std::nullopt, no_answer()});
  return out;
}

std::vector<std::string> DdsMarket::award(const std::string& task_id, const std::optional<Bid>& winner, Time) {
  std::string auction_id;
  {
    MutexLock lock(mutex_);
    auction_id = auction_of_[task_id];
    auction_of_.erase(task_id);
  }
  AuctionMessage m;
  m.kind = "award";
  m.auction_id = auction_id;
  m.task_id = task_id;
  if (!winner) {
    send(std::move(m));
    return {};
  }
  m.winner = winner->bidder;
  m.instance = winner->instance;
  m.cost = winner->cost;
  m.members = winner->coalition;
  std::set<std::string> robots;
  for (const std::string& x : winner->coalition) robots.insert(robot_of(x));
  const auto answers = award_and_wait(std::move(m), robots);
  std::vector<std::string> failed;
  std::set<std::string> confirmed;
  for (const AuctionMessage& a : answers) {
    confirmed.insert(a.sender);
    failed.insert(failed.end(), a.members.begin(), a.members.end());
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
    out.round = id_ + "/" + std::to_string(next_++);
    counts_.try_emplace(out.round, 0);
  }
  auto c = open(out.round);
  AuctionMessage m;
  m.kind = "announce";
  m.auction_id = out.round;
  m.deadline = options_.bid_window;
  m.excluded.assign(excluded.begin(), excluded.end());
  std::map<std::string, std::size_t> index;
  for (const TaskSpec& task : tasks) {
    index[task.id] = m.entries.size();
    m.entries.push_back({task.id, task.kind, params_to_json(task.params), {}, {}, 0.0, {}, true, {}});
  }
  auto answers = announce_and_wait(std::move(m), c, excluded);
  out.tasks.resize(tasks.size());
  for (const AuctionMessage& a : answers) {
    if (a.kind != "answers") continue;
    std::set<std::size_t> answered;
    for (const AuctionMessage::Entry& e : a.entries) {
      auto it = index.find(e.task_id);
      if (it == index.end() || !answered.insert(it->second).second) continue;  // not of this round, or said twice
      BidAnswer b{a.sender, std::nullopt, e.reason};
      if (!e.instance.empty()) b.bid = Bid{e.task_id, a.sender, e.instance, e.members, e.cost, out.round, e.held};
      out.tasks[it->second].push_back(std::move(b));
    }
    for (std::size_t k = 0; k < tasks.size(); ++k) {
      if (answered.count(k) == 0) out.tasks[k].push_back({a.sender, std::nullopt, "its answer did not mention the task"});
    }
  }
  for (const std::string& r : silent(*c, excluded)) {
    for (auto& task : out.tasks) task.push_back({r, std::nullopt, no_answer()});
  }
  return out;
}

std::map<std::string, std::vector<std::string>> DdsMarket::award_round(const std::string& round, const Awards& awards,
                                                                       Time) {
  AuctionMessage m;
  m.kind = "award";
  m.auction_id = round;
  std::set<std::string> robots;  // of every coalition
  for (const auto& [task, winner] : awards) {
    AuctionMessage::Entry e;
    e.task_id = task;
    if (winner) {
      e.bidder = winner->bidder;
      e.instance = winner->instance;
      e.cost = winner->cost;
      e.members = winner->coalition;
      e.held = winner->held;
      for (const std::string& x : winner->coalition) robots.insert(robot_of(x));
    }
    m.entries.push_back(std::move(e));
  }
  const auto answers = award_and_wait(std::move(m), robots);
  std::map<std::string, std::vector<std::string>> failed;
  std::set<std::pair<std::string, std::string>> confirmed;  // (robot, task)
  for (const AuctionMessage& a : answers) {
    for (const AuctionMessage::Entry& e : a.entries) {
      confirmed.insert({a.sender, e.task_id});
      failed[e.task_id].insert(failed[e.task_id].end(), e.members.begin(), e.members.end());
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

void DdsMarket::release_task(const std::string& task_id, Time) {
  AuctionMessage m;
  m.kind = "withdraw";
  m.task_id = task_id;
  send(std::move(m));
}

}  // namespace comutar
