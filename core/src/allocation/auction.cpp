#include "allocation/auction.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include <spdlog/spdlog.h>

namespace comutar {

bool valid_cost(double cost) { return std::isfinite(cost) && cost >= 0.0; }

namespace {

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

// Holds the robot's lock for a participant call.
class COMUTAR_SCOPED_CAPABILITY ParticipantLock {
 public:
  explicit ParticipantLock(AuctionParticipant& p) COMUTAR_ACQUIRE(p.robot_lock_) : m_(p.robot_lock_) { m_.lock(); }
  ~ParticipantLock() COMUTAR_RELEASE() { m_.unlock(); }
  ParticipantLock(const ParticipantLock&) = delete;
  ParticipantLock& operator=(const ParticipantLock&) = delete;

 private:
  OptionalMutex& m_;
};

// Runs `f` with the robot's lock given up, while other robots answer, and takes the lock again
// (also when `f` throws). The analysis checks `f` as a function of its own, which holds no lock:
// a use of the robot in it is refused. (Not a scoped unlocker: clang 14 loses track of one.)
template <class F>
auto without_robot_lock(AuctionParticipant& self, F&& f) COMUTAR_REQUIRES(self.robot_lock()) COMUTAR_NO_THREAD_SAFETY_ANALYSIS {
  struct Relock {
    OptionalMutex& m;
    ~Relock() { m.lock(); }
  };
  self.robot_lock().unlock();
  Relock relock{self.robot_lock()};
  return f();
}

std::optional<Sample> AuctionParticipant::latest(const std::string& instance, const std::string& port) {
  ParticipantLock lock(*this);
  return robot_->latest(instance, port);
}

bool AuctionParticipant::claim(const std::string& instance) {
  MutexLock lock(state_mutex_);
  return busy_.insert(instance).second;
}

void AuctionParticipant::unclaim(const std::string& instance) {
  MutexLock lock(state_mutex_);
  busy_.erase(instance);
}

void AuctionParticipant::start_evaluation(const std::string& task_id) {
  MutexLock lock(state_mutex_);
  ++inflight_[task_id];
}

bool AuctionParticipant::finish_evaluation(const std::string& task_id) {
  MutexLock lock(state_mutex_);
  const bool late = stale_.count(task_id) != 0;
  if (--inflight_[task_id] <= 0) {
    inflight_.erase(task_id);
    stale_.erase(task_id);
  }
  return late;
}

void AuctionParticipant::hold(const std::string& key, Held h) {
  MutexLock lock(state_mutex_);
  h.since = wall_seconds();
  held_[key] = std::move(h);
}

std::vector<AuctionParticipant::Running> AuctionParticipant::running() const {
  MutexLock lock(state_mutex_);
  std::vector<Running> out;
  for (const auto& [key, h] : held_) {
    if (h.settled && h.task) out.push_back({*h.task, h.lead, h.instances, h.round});
  }
  return out;
}

namespace {

// The framework's types that carry poses in the producing robot's frame (comutar/frames.hpp):
// from another robot, such data is right only through an action that re-expresses it
// (import_data, taking export_data's map-frame data, says so with its "from_action").
bool frame_bound(const std::string& type) {
  static const std::set<std::string> kFrameBound = {"range-data", "robot-pose", "box-pose", "obstacles", "velocity-command"};
  return kFrameBound.count(type) != 0;
}

// Feeds every input of one way of completing a chain from the cheapest producer another robot
// offers (whose own chain is completed the same way, one level deeper); an error at the first
// input nobody can feed. What was taken is in `out`, for the caller to give back. Called with the
// robot's lock held; gives it up while other robots answer.
Status borrow_one(AuctionParticipant& self, const std::vector<Robot::MissingInput>& option, const std::string& task_id,
                  const std::string& round, Market& market, Time t, int depth, BorrowedInputs& out)
    COMUTAR_REQUIRES(self.robot_lock()) {
  for (const Robot::MissingInput& m : option) {
    if (depth >= market.max_depth) {
      return Error(ErrorCode::kFailedPrecondition,
                   "input " + m.instance + "/" + m.port + " needs a producer deeper than the limit");
    }
    if (m.producer_action.empty() && frame_bound(m.type)) {
      return Error(ErrorCode::kFailedPrecondition,
                   "input " + m.instance + "/" + m.port + " takes " + m.type + ", which is in its robot's frame: no producer on " +
                       self.id() + " can serve it, and another robot's would be in another frame (only an action that names "
                       "its source, as import_data names export_data, takes it from another robot)");
    }
    const std::vector<ProducerOffer> offers = without_robot_lock(self, [&] {
      return market.request_offers({task_id, self.id(), m.type, m.producer_action, depth + 1, round}, t);
    });
    std::optional<ProducerOffer> best;
    for (const ProducerOffer& o : offers) {
      if (!valid_cost(o.cost) || o.robot == self.id()) {
        market.release_offer(task_id, o, t);
        continue;
      }
      if (!best || o.cost < best->cost || (o.cost == best->cost && o.robot < best->robot)) {
        if (best) market.release_offer(task_id, *best, t);
        best = o;
      } else {
        market.release_offer(task_id, o, t);
      }
    }
    if (!best) {
      return Error(ErrorCode::kNotFound, "no robot produces " + m.type +
                                             (m.producer_action.empty() ? "" : " with " + m.producer_action) + " for " +
                                             m.instance + "/" + m.port);
    }
    Status fed = self.robot().connect_feed(m.instance, m.port, market.feed(*best));
    if (!fed.ok()) {
      market.release_offer(task_id, *best, t);
      return fed;
    }
    out.feeds.emplace_back(m.instance, m.port);
    out.offers.push_back(*best);
    out.cost += best->cost;
  }
  return {};
}

void give_back(AuctionParticipant& self, const std::string& task_id, Market& market, const BorrowedInputs& b, Time t)
    COMUTAR_REQUIRES(self.robot_lock()) {
  for (const auto& [inst, port] : b.feeds) self.robot().disconnect_feed(inst, port);
  for (const ProducerOffer& o : b.offers) market.release_offer(task_id, o, t);
}

// Connects the inputs of `instance`'s chain that no local producer serves to producers other
// robots offer (the cheapest each), trying the ways of completing the chain in turn; an error
// (the first way's), with everything given back, when none works.
Status borrow_inputs(AuctionParticipant& self, const std::string& instance, const std::string& task_id,
                     const std::string& round, Market& market, Time t, int depth, BorrowedInputs& out)
    COMUTAR_REQUIRES(self.robot_lock()) {
  const auto options = self.robot().missing_inputs(instance);
  if (options.empty()) return {};
  std::optional<Error> first;
  for (const auto& option : options) {
    BorrowedInputs attempt;
    Status borrowed = borrow_one(self, option, task_id, round, market, t, depth, attempt);
    if (borrowed.ok()) {
      out = std::move(attempt);
      return {};
    }
    give_back(self, task_id, market, attempt, t);
    if (!first) first = borrowed.error();
  }
  return Error(first->code(), instance + ": " + first->message());
}

// Σ of the chain members' cost estimates for the task (Alg. 1's bid), or an error. An admitted
// chain's idle producers run once first, so that the estimates see where the robot is.
Result<double> chain_cost(Robot& robot, const std::string& instance, const TaskSpec& task, Time t) {
  robot.preview_chain(instance, t);
  double total = 0.0;
  for (const std::string& member : robot.chain_of(instance)) {
    COMUTAR_ASSIGN_OR_RETURN(auto c, robot.cost_estimate(member, task));
    total += c;
  }
  return total;
}

}  // namespace

std::optional<double> AuctionParticipant::admit_candidate(const std::string& inst, const TaskSpec& task, Market& market,
                                                          Time t, int depth, const std::string& round,
                                                          BorrowedInputs& borrowed, std::string& reason) {
  if (Status s = borrow_inputs(*this, inst, task.id, round, market, t, depth, borrowed); !s.ok()) {
    reason = s.message();
    drop_candidate(inst, task.id, market, borrowed, t, false);
    return std::nullopt;
  }
  auto admitted = robot_->admit(inst, t);  // Alg. 1's first test, reserving on every ledger touched
  if (!admitted) {
    reason = inst + ": " + admitted.error().message();
    drop_candidate(inst, task.id, market, borrowed, t, false);
    return std::nullopt;
  }
  auto cost = chain_cost(*robot_, inst, task, t);
  if (!cost) {
    reason = cost.error().message();
    drop_candidate(inst, task.id, market, borrowed, t, true);
    return std::nullopt;
  }
  return *cost + borrowed.cost;
}

void AuctionParticipant::drop_candidate(const std::string& inst, const std::string& task_id, Market& market,
                                        const BorrowedInputs& borrowed, Time t, bool admitted) {
  if (admitted) (void)robot_->release(inst, t);
  give_back(*this, task_id, market, borrowed, t);
  unclaim(inst);
}

Result<Bid> AuctionParticipant::bid(const TaskSpec& task, Market& market, Time t, int depth, const std::string& round) {
  ParticipantLock lock(*this);
  std::string reason = "no action of " + id() + " accomplishes '" + task.kind + "'";
  {
    MutexLock state(state_mutex_);
    if (held_.count(task.id) != 0 || !bidding_.insert(task.id).second) {
      return Error(ErrorCode::kAlreadyExists, id() + " already holds task " + task.id + " (or is bidding for it)");
    }
  }
  struct EndBidding {
    AuctionParticipant& self;
    const std::string& task;
    ~EndBidding() {
      MutexLock state(self.state_mutex_);
      self.bidding_.erase(task);
    }
  } end_bidding{*this, task.id};
  start_evaluation(task.id);
  std::optional<Bid> best;
  BorrowedInputs best_borrowed;
  for (const std::string& inst : robot_->instances()) {
    const ActionManifest* m = robot_->manifest_of(inst);
    if (std::find(m->tasks.begin(), m->tasks.end(), task.kind) == m->tasks.end()) continue;
    if (*robot_->state(inst) != ActionState::kIdle) {
      reason = inst + " is " + to_string(*robot_->state(inst));
      continue;
    }
    if (!claim(inst)) {
      reason = inst + " is being evaluated for another task";
      continue;
    }
    Status configured = robot_->configure_for_task(inst, task);
    if (!configured.ok()) {
      reason = configured.message();
      unclaim(inst);
      continue;
    }
    BorrowedInputs borrowed;
    const auto cost = admit_candidate(inst, task, market, t, depth, round, borrowed, reason);
    if (!cost) continue;
    if (best && *cost >= best->cost) {
      drop_candidate(inst, task.id, market, borrowed, t, true);
      continue;
    }
    if (best) drop_candidate(best->instance, task.id, market, best_borrowed, t, true);
    Bid b;
    b.task_id = task.id;
    b.bidder = id();
    b.instance = inst;
    b.cost = *cost;
    for (const std::string& member : robot_->chain_of(inst)) b.coalition.push_back(id() + "/" + member);
    for (const ProducerOffer& o : borrowed.offers) b.coalition.insert(b.coalition.end(), o.coalition.begin(), o.coalition.end());
    best = std::move(b);
    best_borrowed = borrowed;
  }
  const bool late = finish_evaluation(task.id);  // settled while we were asking others?
  if (!best) return Error(ErrorCode::kFailedPrecondition, reason);
  unclaim(best->instance);
  if (late) {
    (void)robot_->release(best->instance, t);
    give_back(*this, task.id, market, best_borrowed, t);
    return Error(ErrorCode::kFailedPrecondition, "task " + task.id + " closed before the bid was ready");
  }
  hold(task.id, {{best->instance}, best_borrowed.feeds, false, 0.0, round, task, {}});
  return *best;
}

std::optional<Bid> AuctionParticipant::quote(const TaskSpec& task, Time t) {
  ParticipantLock lock(*this);
  {
    MutexLock state(state_mutex_);
    if (held_.count(task.id) != 0) return std::nullopt;
  }
  std::optional<Bid> best;
  for (const std::string& inst : robot_->instances()) {
    const ActionManifest* m = robot_->manifest_of(inst);
    if (std::find(m->tasks.begin(), m->tasks.end(), task.kind) == m->tasks.end()) continue;
    if (*robot_->state(inst) != ActionState::kIdle || !claim(inst)) continue;
    struct Unclaim {
      AuctionParticipant& self;
      const std::string& inst;
      ~Unclaim() { self.unclaim(inst); }
    } unclaim_at_end{*this, inst};
    if (Status s = robot_->configure_for_task(inst, task); !s.ok()) continue;
    if (!robot_->missing_inputs(inst).empty()) continue;  // a chain with other robots is bid for held, never quoted
    // Admitted (which connects its inputs to the local producers, so that its cost knows where
    // the robot is), costed, and released again.
    if (!robot_->admit(inst, t)) continue;
    auto cost = chain_cost(*robot_, inst, task, t);
    const auto chain = robot_->chain_of(inst);  // while its inputs are connected
    (void)robot_->release(inst, t);
    if (!cost) continue;
    if (best && *cost >= best->cost) continue;
    Bid b;
    b.task_id = task.id;
    b.bidder = id();
    b.instance = inst;
    b.cost = *cost;
    b.held = false;
    for (const std::string& member : chain) b.coalition.push_back(id() + "/" + member);
    best = std::move(b);
  }
  return best;
}

std::vector<BidAnswer> AuctionParticipant::bid_round(const std::vector<TaskSpec>& tasks, Market& market, Time t,
                                                     const std::string& round) {
  // Alternatives are quoted first, while every action is still idle.
  std::vector<std::optional<Bid>> quotes(tasks.size());
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    quotes[k] = quote(tasks[k], t);
    if (quotes[k]) quotes[k]->round = round;
    order.emplace_back(quotes[k] ? quotes[k]->cost : unadmitted_estimate(tasks[k], t).value_or(HUGE_VAL), k);
  }
  std::stable_sort(order.begin(), order.end());
  std::vector<BidAnswer> out(tasks.size());
  Alternatives alternatives;
  std::set<std::string> seen;
  for (const auto& [c, k] : order) {
    BidAnswer& a = out[k];
    a.robot = id();
    if (!seen.insert(tasks[k].id).second) {  // a malformed round: the task is answered once
      a.why = "task " + tasks[k].id + " appears twice in the round";
      continue;
    }
    set_answer(a, bid(tasks[k], market, t, 0, round));
    if (a.bid || !quotes[k]) continue;
    a.bid = quotes[k];
    alternatives.quoted.emplace_back(tasks[k], *quotes[k]);
  }
  if (!alternatives.quoted.empty()) {
    MutexLock state(state_mutex_);
    alternatives.since = wall_seconds();
    alternatives_[round] = std::move(alternatives);
  }
  return out;
}

std::vector<std::string> AuctionParticipant::take(const TaskSpec& task, const Bid& won, Time t, const std::string& round) {
  ParticipantLock lock(*this);
  const std::string member = id() + "/" + won.instance;
  auto state = robot_->state(won.instance);
  if (!state || *state != ActionState::kIdle || !claim(won.instance)) {
    spdlog::warn("[{}] task {}: {} won as an alternative but is no longer idle", id(), task.id, won.instance);
    return {member};
  }
  struct Unclaim {
    AuctionParticipant& self;
    const std::string& inst;
    ~Unclaim() { self.unclaim(inst); }
  } unclaim_at_end{*this, won.instance};
  Status s = robot_->configure_for_task(won.instance, task);
  if (s.ok()) s = robot_->activate(won.instance, t);  // admitted again: what it needs may have gone meanwhile
  if (!s.ok()) {
    spdlog::warn("[{}] task {}: {} won as an alternative but cannot start now: {}", id(), task.id, won.instance,
                 s.message());
    (void)robot_->release(won.instance, t);
    return {member};
  }
  Held h;
  h.instances = {won.instance};
  h.settled = true;
  h.round = round;
  h.task = task;
  h.lead = won.instance;
  hold(task.id, std::move(h));
  return {};
}

Result<Bid> AuctionParticipant::bid_or_alternative(const TaskSpec& task, Market& market, Time t,
                                                   const std::string& round, const std::optional<Bid>& quoted) {
  auto b = bid(task, market, t, 0, round);
  if (b || !quoted || quoted->task_id != task.id || round.empty()) return b;
  Bid alternative = *quoted;
  alternative.round = round;
  MutexLock state(state_mutex_);
  if (held_.count(task.id) != 0) return b;  // held already (another round): nothing to offer
  alternatives_[round] = Alternatives{{{task, alternative}}, wall_seconds()};
  return alternative;
}

bool AuctionParticipant::held_tentatively(const std::string& instance) const {
  MutexLock state(state_mutex_);
  return std::any_of(held_.begin(), held_.end(), [&](const auto& h) {
    return !h.second.settled && std::find(h.second.instances.begin(), h.second.instances.end(), instance) !=
                                    h.second.instances.end();
  });
}

std::vector<std::string> AuctionParticipant::take_alternative(const std::string& task_id, const Bid& won, Time t,
                                                              const std::string& round) {
  std::optional<TaskSpec> task;
  {
    MutexLock state(state_mutex_);
    if (auto it = alternatives_.find(round); it != alternatives_.end()) {
      for (const auto& [spec, quoted] : it->second.quoted) {
        if (spec.id == task_id && quoted.instance == won.instance) task = spec;
      }
      alternatives_.erase(it);
    }
  }
  if (!task) return {id() + "/" + won.instance};  // never quoted here
  return take(*task, won, t, round);
}

std::map<std::string, std::vector<std::string>> AuctionParticipant::settle_round(
    const std::vector<std::pair<std::string, std::optional<Bid>>>& awards, Time t, const std::string& round) {
  Alternatives alternatives;
  {
    MutexLock state(state_mutex_);
    if (auto it = alternatives_.find(round); it != alternatives_.end()) {
      alternatives = std::move(it->second);
      alternatives_.erase(it);
    }
  }
  auto won_alternative = [&](const std::optional<Bid>& w) -> const std::pair<TaskSpec, Bid>* {
    if (!w || w->held || w->bidder != id()) return nullptr;
    for (const auto& q : alternatives.quoted) {
      if (q.first.id == w->task_id && q.second.instance == w->instance) return &q;
    }
    return nullptr;
  };
  std::map<std::string, std::vector<std::string>> failed;
  // What this robot holds is settled first, so that the actions of lost bids are idle again
  // when an alternative that won needs them.
  for (const auto& [task_id, winner] : awards) {
    if (won_alternative(winner) != nullptr) continue;
    const bool unquoted = winner && !winner->held && winner->bidder == id();  // an alternative this robot never sent
    auto f = settle(task_id, unquoted ? std::nullopt : winner, t, round);
    if (unquoted) f.push_back(id() + "/" + winner->instance);
    if (!f.empty()) failed[task_id] = std::move(f);
  }
  for (const auto& [task_id, winner] : awards) {
    if (const auto* q = won_alternative(winner)) {
      auto f = take(q->first, *winner, t, round);
      if (!f.empty()) failed[task_id] = std::move(f);
    }
  }
  return failed;
}

std::vector<std::optional<Bid>> joint_award(const std::vector<std::vector<Bid>>& bids) {
  struct Candidate {
    const Bid* bid;
    std::size_t task;
  };
  std::vector<Candidate> all;
  for (std::size_t k = 0; k < bids.size(); ++k) {
    for (const Bid& b : bids[k]) all.push_back({&b, k});
  }
  std::stable_sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
    if (a.bid->cost != b.bid->cost) return a.bid->cost < b.bid->cost;
    if (a.bid->bidder != b.bid->bidder) return a.bid->bidder < b.bid->bidder;
    return a.task < b.task;
  });
  std::vector<std::optional<Bid>> winners(bids.size());
  std::set<std::pair<std::string, std::string>> leads;  // (bidder, instance) that already won
  for (const Candidate& c : all) {
    if (winners[c.task] || leads.count({c.bid->bidder, c.bid->instance}) != 0) continue;
    winners[c.task] = *c.bid;
    leads.insert({c.bid->bidder, c.bid->instance});
  }
  return winners;
}

std::optional<double> AuctionParticipant::estimate(const TaskSpec& task, Time t) {
  if (auto q = quote(task, t)) return q->cost;
  return unadmitted_estimate(task, t);
}

std::optional<double> AuctionParticipant::unadmitted_estimate(const TaskSpec& task, Time t) {
  ParticipantLock lock(*this);
  std::optional<double> best;
  for (const std::string& inst : robot_->instances()) {
    const ActionManifest* m = robot_->manifest_of(inst);
    if (std::find(m->tasks.begin(), m->tasks.end(), task.kind) == m->tasks.end()) continue;
    if (*robot_->state(inst) != ActionState::kIdle || !claim(inst)) continue;
    if (robot_->configure_for_task(inst, task).ok()) {
      auto c = chain_cost(*robot_, inst, task, t);
      if (c && valid_cost(*c) && (!best || *c < *best)) best = *c;
    }
    unclaim(inst);
  }
  return best;
}

Result<ProducerOffer> AuctionParticipant::offer(const std::string& type, const std::string& from_action,
                                                const std::string& task_id, Market& market, Time t, int depth,
                                                const std::string& round) {
  ParticipantLock lock(*this);
  start_evaluation(task_id);
  const TaskSpec as_producer{task_id, "produce " + type, {}};
  std::string reason = id() + " has no idle producer of " + type + (from_action.empty() ? "" : " with " + from_action);
  for (const std::string& inst : robot_->instances()) {
    if (*robot_->state(inst) != ActionState::kIdle) continue;
    const ActionManifest* m = robot_->manifest_of(inst);
    if (!from_action.empty() && m->name != from_action) continue;
    const Port* port = nullptr;
    for (const Port& out : m->outputs) {
      if (robot_->port_type(inst, out) == type) port = &out;
    }
    if (port == nullptr || !claim(inst)) continue;
    BorrowedInputs borrowed;
    const auto cost = admit_candidate(inst, as_producer, market, t, depth, round, borrowed, reason);
    if (!cost) continue;
    unclaim(inst);
    if (finish_evaluation(task_id)) {  // the task was settled while we asked others
      (void)robot_->release(inst, t);
      give_back(*this, task_id, market, borrowed, t);
      return Error(ErrorCode::kFailedPrecondition, "task " + task_id + " closed before the offer was ready");
    }
    ProducerOffer o{id(), inst, port->name, type, {}, *cost};
    for (const std::string& member : robot_->chain_of(inst)) o.coalition.push_back(id() + "/" + member);
    for (const ProducerOffer& b : borrowed.offers) o.coalition.insert(o.coalition.end(), b.coalition.begin(), b.coalition.end());
    // Held under "<task>#<instance>" until the bidder keeps it (settle) or gives it back.
    hold(task_id + "#" + inst, {{inst}, borrowed.feeds, false, 0.0, round, std::nullopt, {}});
    return o;
  }
  (void)finish_evaluation(task_id);
  return Error(ErrorCode::kNotFound, reason);
}

std::vector<std::string> AuctionParticipant::settle(const std::string& task_id, const std::optional<Bid>& winner, Time t,
                                                    const std::string& round) {
  ParticipantLock lock(*this);
  std::vector<std::string> members;
  if (winner) {
    const std::string prefix = id() + "/";
    for (const std::string& m : winner->coalition) {
      if (m.rfind(prefix, 0) == 0) members.push_back(m.substr(prefix.size()));
    }
  }
  std::map<std::string, Held> mine;  // everything this robot holds for the task: its bid, producers it offered
  {
    MutexLock state(state_mutex_);
    if (!round.empty()) alternatives_.erase(round);  // an alternative of the round was not taken
    if (inflight_.count(task_id) != 0) stale_.insert(task_id);
    for (auto it = held_.begin(); it != held_.end();) {
      if (!it->second.settled && (round.empty() || it->second.round == round) &&
          (it->first == task_id || it->first.rfind(task_id + "#", 0) == 0)) {
        mine.insert(*it);
        it = held_.erase(it);
      } else {
        ++it;
      }
    }
  }
  Held kept;
  kept.settled = true;
  std::vector<std::string> failed;
  for (const auto& [key, h] : mine) {
    if (h.task) kept.task = h.task;
    bool any = false;
    for (const std::string& inst : h.instances) {
      if (std::find(members.begin(), members.end(), inst) == members.end()) {
        (void)robot_->release(inst, t);
        continue;
      }
      Status s = robot_->activate(inst, t);
      if (!s.ok()) {
        spdlog::error("[{}] task {}: {} won but cannot start: {}", id(), task_id, inst, s.message());
        (void)robot_->release(inst, t);
        failed.push_back(id() + "/" + inst);
        continue;
      }
      kept.instances.push_back(inst);
      any = true;
    }
    for (const auto& feed : h.feeds) {
      if (any) {
        kept.feeds.push_back(feed);
      } else {
        robot_->disconnect_feed(feed.first, feed.second);
      }
    }
  }
  // A member named in the award that this robot does not hold (its hold expired) did not start.
  for (const std::string& m : members) {
    if (std::find(kept.instances.begin(), kept.instances.end(), m) != kept.instances.end()) continue;
    bool tried = std::find(failed.begin(), failed.end(), id() + "/" + m) != failed.end();
    bool is_chain_member = false;
    for (const std::string& k : kept.instances) {
      const auto chain = robot_->chain_of(k);
      is_chain_member = is_chain_member || std::find(chain.begin(), chain.end(), m) != chain.end();
    }
    if (!tried && !is_chain_member) failed.push_back(id() + "/" + m);
  }
  if (winner && winner->bidder == id() &&
      std::find(kept.instances.begin(), kept.instances.end(), winner->instance) != kept.instances.end()) {
    kept.lead = winner->instance;
  }
  if (!kept.task) kept.task = TaskSpec{task_id, {}, {}};
  kept.round = round;
  if (!kept.instances.empty()) hold(task_id, std::move(kept));
  return failed;
}

AuctionParticipant::Released AuctionParticipant::release_task(const std::string& task_id, Time t,
                                                              const std::string& round) {
  ParticipantLock lock(*this);
  std::optional<Held> h;
  {
    MutexLock state(state_mutex_);
    auto it = held_.find(task_id);
    if (it == held_.end() || (!round.empty() && it->second.round != round)) return {};
    h = std::move(it->second);
    held_.erase(it);
  }
  Released out;
  for (const std::string& inst : h->instances) {
    (void)robot_->release(inst, t);
    out.instances.push_back(inst);
  }
  for (const auto& [inst, port] : h->feeds) robot_->disconnect_feed(inst, port);
  out.holders_left = robot_->ledger().holders().size();
  return out;
}

bool AuctionParticipant::hold_still(const std::string& task_id, const std::string& round, bool held) {
  ParticipantLock lock(*this);
  std::vector<std::string> instances;
  {
    MutexLock state(state_mutex_);
    auto it = held_.find(task_id);
    if (it == held_.end() || it->second.round != round) return false;
    instances = it->second.instances;
  }
  robot_->hold_still(instances, held);
  return true;
}

std::size_t AuctionParticipant::expire_tentative(double max_age, Time t) {
  std::vector<std::string> old;
  {
    MutexLock state(state_mutex_);
    const double now = wall_seconds();
    for (const auto& [key, h] : held_) {
      if (!h.settled && now - h.since > max_age) old.push_back(key);
    }
    for (auto it = alternatives_.begin(); it != alternatives_.end();) {  // they hold nothing: forgotten
      it = now - it->second.since > max_age ? alternatives_.erase(it) : std::next(it);
    }
  }
  for (const std::string& key : old) {
    spdlog::warn("[{}] {}: tentative reservation never settled; released", id(), key);
    release_task(key, t);
  }
  return old.size();
}

std::size_t AuctionParticipant::expire_rounds(const std::set<std::string>& rounds, Time t) {
  std::vector<std::pair<std::string, std::string>> old;  // key, round
  {
    MutexLock state(state_mutex_);
    for (const auto& [key, h] : held_) {
      if (!h.settled && rounds.count(h.round) != 0) old.emplace_back(key, h.round);
    }
    for (const std::string& r : rounds) alternatives_.erase(r);
  }
  for (const auto& [key, round] : old) {
    spdlog::warn("[{}] {}: round {} closed with no award heard; its tentative reservation released", id(), key, round);
    release_task(key, t, round);
  }
  return old.size();
}

}  // namespace comutar
