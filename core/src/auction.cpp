#include "auction.hpp"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>

namespace comutar {

bool valid_cost(double cost) { return std::isfinite(cost) && cost >= 0.0; }

AuctionParticipant* Market::find(const std::string& robot) {
  for (AuctionParticipant* p : participants()) {
    if (p->id() == robot) return p;
  }
  return nullptr;
}

namespace {

// An input fed in process from another robot's output, for as long as that robot is on the market.
class MarketFeed final : public InputFeed {
 public:
  MarketFeed(Market& market, ProducerOffer producer) : market_(market), producer_(std::move(producer)) {}
  std::optional<Sample> latest() const override {
    AuctionParticipant* p = market_.find(producer_.robot);
    if (p == nullptr) return std::nullopt;  // the producer's robot has left
    return p->robot().latest(producer_.instance, producer_.port);
  }
  std::string describe() const override { return producer_.robot + "/" + producer_.instance + "/" + producer_.port; }

 private:
  Market& market_;
  ProducerOffer producer_;
};

// What one candidate chain took from other robots, so that it can be given back.
struct Borrowed {
  std::vector<ProducerOffer> offers;
  std::vector<std::pair<std::string, std::string>> feeds;  // (instance, port) on this robot
  double cost = 0.0;
};

}  // namespace

void InProcessMarket::remove(const std::string& robot) {
  participants_.erase(std::remove_if(participants_.begin(), participants_.end(),
                                     [&](AuctionParticipant* p) { return p->id() == robot; }),
                      participants_.end());
}

std::shared_ptr<InputFeed> InProcessMarket::feed(const ProducerOffer& producer) {
  return std::make_shared<MarketFeed>(*this, producer);
}

namespace {

// Feeds every input of one way of completing a chain from the cheapest producer another robot
// offers (whose own chain is completed the same way, one level deeper); false at the first input
// nobody can feed. What was taken is in `out`, for the caller to give back.
bool borrow_one(AuctionParticipant& self, const std::vector<Robot::MissingInput>& option, const std::string& task_id,
                Market& market, Time t, int depth, Borrowed& out, std::string* why) {
  Robot& robot = self.robot();
  for (const Robot::MissingInput& m : option) {
    if (depth >= market.max_depth) {
      if (why) *why = "input " + m.instance + "/" + m.port + " needs a producer deeper than the limit";
      return false;
    }
    std::optional<ProducerOffer> best;
    AuctionParticipant* best_from = nullptr;
    for (AuctionParticipant* p : market.participants()) {
      if (p == &self) continue;
      market.messages += 2;  // the request and its answer
      auto o = p->offer(m.type, m.producer_action, task_id, market, t, depth + 1);
      if (!o) continue;
      if (!best || o->cost < best->cost) {
        if (best) best_from->release_task(task_id + "#" + best->instance, t);
        best = o;
        best_from = p;
      } else {
        p->release_task(task_id + "#" + o->instance, t);
      }
    }
    if (!best) {
      if (why) {
        *why = "no robot produces " + m.type + (m.producer_action.empty() ? "" : " with " + m.producer_action) + " for " +
               m.instance + "/" + m.port;
      }
      return false;
    }
    Status fed = robot.connect_feed(m.instance, m.port, market.feed(*best));
    if (!fed.ok()) {
      if (why) *why = fed.message();
      best_from->release_task(task_id + "#" + best->instance, t);
      return false;
    }
    out.feeds.emplace_back(m.instance, m.port);
    out.offers.push_back(*best);
    out.cost += best->cost;
  }
  return true;
}

void give_back(AuctionParticipant& self, const std::string& task_id, Market& market, const Borrowed& b, Time t);

// Connects the inputs of `instance`'s chain that no local producer serves to producers other
// robots offer (the cheapest each), trying the ways of completing the chain in turn; false,
// with everything given back, when none works.
bool borrow_inputs(AuctionParticipant& self, const std::string& instance, const std::string& task_id, Market& market,
                   Time t, int depth, Borrowed& out, std::string* why) {
  const auto options = self.robot().missing_inputs(instance);
  if (options.empty()) return true;
  std::string reason;
  for (const auto& option : options) {
    Borrowed attempt;
    std::string r;
    if (borrow_one(self, option, task_id, market, t, depth, attempt, &r)) {
      out = std::move(attempt);
      return true;
    }
    give_back(self, task_id, market, attempt, t);
    if (reason.empty()) reason = r;
  }
  if (why) *why = instance + ": " + reason;
  return false;
}

void give_back(AuctionParticipant& self, const std::string& task_id, Market& market, const Borrowed& b, Time t) {
  for (const auto& [inst, port] : b.feeds) self.robot().disconnect_feed(inst, port);
  for (const ProducerOffer& o : b.offers) {
    if (AuctionParticipant* p = market.find(o.robot)) p->release_task(task_id + "#" + o.instance, t);
  }
}

// Σ of the chain members' cost estimates for the task (Alg. 1's bid), or an error.
Result<double> chain_cost(Robot& robot, const std::string& instance, const TaskSpec& task) {
  double total = 0.0;
  for (const std::string& member : robot.chain_of(instance)) {
    auto c = robot.cost_estimate(member, task);
    if (!c) return c.error();
    total += *c;
  }
  return total;
}

}  // namespace

std::optional<Bid> AuctionParticipant::bid(const TaskSpec& task, Market& market, Time t, int depth, std::string* why) {
  std::string reason = "no action of " + id() + " accomplishes '" + task.kind + "'";
  if (held_.count(task.id) != 0) {
    if (why) *why = id() + " already holds task " + task.id;
    return std::nullopt;
  }
  std::optional<Bid> best;
  Borrowed best_borrowed;
  for (const std::string& inst : robot_.instances()) {
    const ActionManifest* m = robot_.manifest_of(inst);
    if (std::find(m->tasks.begin(), m->tasks.end(), task.kind) == m->tasks.end()) continue;
    if (*robot_.state(inst) != ActionState::kIdle) {
      reason = inst + " is " + to_string(*robot_.state(inst));
      continue;
    }
    Status configured = robot_.configure_for_task(inst, task);
    if (!configured.ok()) {
      reason = configured.message();
      continue;
    }
    Borrowed borrowed;
    if (!borrow_inputs(*this, inst, task.id, market, t, depth, borrowed, &reason)) {
      give_back(*this, task.id, market, borrowed, t);
      continue;
    }
    auto admitted = robot_.admit(inst, t);  // Alg. 1's first test, reserving on every ledger touched
    if (!admitted) {
      reason = inst + ": " + admitted.error().message();
      give_back(*this, task.id, market, borrowed, t);
      continue;
    }
    auto cost = chain_cost(robot_, inst, task);
    if (!cost) {
      reason = cost.error().message();
      (void)robot_.release(inst, t);
      give_back(*this, task.id, market, borrowed, t);
      continue;
    }
    const double total = *cost + borrowed.cost;
    if (best && total >= best->cost) {
      (void)robot_.release(inst, t);
      give_back(*this, task.id, market, borrowed, t);
      continue;
    }
    if (best) {
      (void)robot_.release(best->instance, t);
      give_back(*this, task.id, market, best_borrowed, t);
    }
    Bid b;
    b.task_id = task.id;
    b.bidder = id();
    b.instance = inst;
    b.cost = total;
    for (const std::string& member : robot_.chain_of(inst)) b.coalition.push_back(id() + "/" + member);
    for (const ProducerOffer& o : borrowed.offers) b.coalition.insert(b.coalition.end(), o.coalition.begin(), o.coalition.end());
    best = std::move(b);
    best_borrowed = borrowed;
  }
  if (!best) {
    if (why) *why = reason;
    return std::nullopt;
  }
  held_[task.id] = {best->instance};
  fed_[task.id] = best_borrowed.feeds;
  return best;
}

std::optional<ProducerOffer> AuctionParticipant::offer(const std::string& type, const std::string& from_action,
                                                       const std::string& task_id, Market& market, Time t, int depth) {
  const TaskSpec as_producer{task_id, "produce " + type, {}};
  for (const std::string& inst : robot_.instances()) {
    if (*robot_.state(inst) != ActionState::kIdle) continue;
    const ActionManifest* m = robot_.manifest_of(inst);
    if (!from_action.empty() && m->name != from_action) continue;
    const Port* port = nullptr;
    for (const Port& out : m->outputs) {
      if (robot_.port_type(inst, out) == type) port = &out;
    }
    if (port == nullptr) continue;
    Borrowed borrowed;
    if (!borrow_inputs(*this, inst, task_id, market, t, depth, borrowed, nullptr)) {
      give_back(*this, task_id, market, borrowed, t);
      continue;
    }
    auto admitted = robot_.admit(inst, t);
    if (!admitted) {
      give_back(*this, task_id, market, borrowed, t);
      continue;
    }
    auto cost = chain_cost(robot_, inst, as_producer);
    if (!cost) {
      (void)robot_.release(inst, t);
      give_back(*this, task_id, market, borrowed, t);
      continue;
    }
    ProducerOffer o{id(), inst, port->name, type, {}, *cost + borrowed.cost};
    for (const std::string& member : robot_.chain_of(inst)) o.coalition.push_back(id() + "/" + member);
    for (const ProducerOffer& b : borrowed.offers) o.coalition.insert(o.coalition.end(), b.coalition.begin(), b.coalition.end());
    // Held under "<task>#<instance>" until the bidder keeps it (settle) or gives it back.
    held_[task_id + "#" + inst] = {inst};
    fed_[task_id + "#" + inst] = borrowed.feeds;
    return o;
  }
  return std::nullopt;
}

void AuctionParticipant::settle(const std::string& task_id, const std::optional<Bid>& winner, Time t) {
  std::vector<std::string> members;
  if (winner) {
    const std::string prefix = id() + "/";
    for (const std::string& m : winner->coalition) {
      if (m.rfind(prefix, 0) == 0) members.push_back(m.substr(prefix.size()));
    }
  }
  // Everything this robot holds for the task: its own bid, and producers it offered.
  std::vector<std::string> keys;
  for (const auto& [key, insts] : held_) {
    if (key == task_id || key.rfind(task_id + "#", 0) == 0) keys.push_back(key);
  }
  std::vector<std::string> kept;
  std::vector<std::pair<std::string, std::string>> kept_feeds;
  for (const std::string& key : keys) {
    bool any = false;
    for (const std::string& inst : held_[key]) {
      if (std::find(members.begin(), members.end(), inst) == members.end()) {
        (void)robot_.release(inst, t);
        continue;
      }
      Status s = robot_.activate(inst, t);
      if (!s.ok()) {
        spdlog::error("[{}] task {}: {} won but cannot start: {}", id(), task_id, inst, s.message());
        (void)robot_.release(inst, t);
        continue;
      }
      kept.push_back(inst);
      any = true;
    }
    for (const auto& feed : fed_[key]) {
      if (any) {
        kept_feeds.push_back(feed);
      } else {
        robot_.disconnect_feed(feed.first, feed.second);
      }
    }
    held_.erase(key);
    fed_.erase(key);
  }
  if (!kept.empty()) {
    held_[task_id] = kept;
    fed_[task_id] = kept_feeds;
  }
}

void AuctionParticipant::release_task(const std::string& task_id, Time t) {
  auto it = held_.find(task_id);
  if (it != held_.end()) {
    for (const std::string& inst : it->second) (void)robot_.release(inst, t);
    held_.erase(it);
  }
  if (auto f = fed_.find(task_id); f != fed_.end()) {
    for (const auto& [inst, port] : f->second) robot_.disconnect_feed(inst, port);
    fed_.erase(f);
  }
}

Result<AuctionOutcome> Auctioneer::run(const TaskSpec& task, Time t, const std::set<std::string>& excluded) {
  if (task.id.empty()) return Error(ErrorCode::kInvalidArgument, "a task needs an id");
  if (awarded_.count(task.id) != 0) {
    return Error(ErrorCode::kAlreadyExists, "task " + task.id + " is already allocated to " + awarded_[task.id].bidder);
  }
  AuctionOutcome out;
  out.task_id = task.id;
  market_.messages = 0;
  const auto participants = market_.participants();
  out.messages += participants.size();  // the announcement reaches every robot
  for (AuctionParticipant* p : participants) {
    if (excluded.count(p->id()) != 0) {
      out.refusals.push_back(p->id() + ": not asked");
      continue;
    }
    std::string why;
    auto b = p->bid(task, market_, t, 0, &why);
    ++out.messages;  // a bid or a refusal
    if (!b) {
      out.refusals.push_back(p->id() + ": " + why);
      continue;
    }
    if (!valid_cost(b->cost) || b->task_id != task.id) {
      out.refusals.push_back(p->id() + ": invalid bid (cost " + std::to_string(b->cost) + ")");
      continue;
    }
    out.bids.push_back(*b);
  }
  for (const Bid& b : out.bids) {
    if (!out.winner || b.cost < out.winner->cost || (b.cost == out.winner->cost && b.bidder < out.winner->bidder)) {
      out.winner = b;
    }
  }
  for (AuctionParticipant* p : participants) p->settle(task.id, out.winner, t);
  out.messages += participants.size() + market_.messages;  // the award reaches every robot
  if (out.winner) awarded_[task.id] = *out.winner;
  return out;
}

void Auctioneer::release(const std::string& task_id, Time t) {
  for (AuctionParticipant* p : market_.participants()) p->release_task(task_id, t);
  awarded_.erase(task_id);
}

}  // namespace comutar
