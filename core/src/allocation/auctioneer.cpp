#include "allocation/auction.hpp"

#include <algorithm>
#include <set>

#include <spdlog/spdlog.h>

namespace comutar {

Status Auctioneer::open_tasks(const std::vector<TaskSpec>& tasks) {
  MutexLock lock(mutex_);
  std::set<std::string> ids;
  for (const TaskSpec& task : tasks) {
    if (task.id.empty()) return Error(ErrorCode::kInvalidArgument, "a task needs an id");
    if (!ids.insert(task.id).second) {
      return Error(ErrorCode::kInvalidArgument, "task " + task.id + " appears twice in one round");
    }
    if (awarded_.count(task.id) != 0) {
      return Error(ErrorCode::kAlreadyExists, "task " + task.id + " is already allocated to " + awarded_[task.id].bidder);
    }
    if (open_.count(task.id) != 0) return Error(ErrorCode::kAlreadyExists, "task " + task.id + " is already being auctioned");
  }
  open_.insert(ids.begin(), ids.end());
  return {};
}

void Auctioneer::close_tasks(const std::vector<AuctionOutcome>& outs) {
  MutexLock lock(mutex_);
  for (const AuctionOutcome& out : outs) {
    open_.erase(out.task_id);
    if (out.winner) awarded_[out.task_id] = *out.winner;
  }
}

namespace {

// One task's answers: valid bids, and why each other robot did not bid.
AuctionOutcome sort_answers(const TaskSpec& task, std::vector<BidAnswer>& answers, const std::set<std::string>& excluded) {
  AuctionOutcome out;
  out.task_id = task.id;
  for (const std::string& r : excluded) out.refusals.push_back(r + ": not asked");
  for (BidAnswer& a : answers) {
    if (!a.bid) {
      out.refusals.push_back(a.robot + ": " + a.why);
      continue;
    }
    if (!valid_cost(a.bid->cost) || a.bid->task_id != task.id || a.bid->bidder != a.robot) {
      out.refusals.push_back(a.robot + ": invalid bid (cost " + std::to_string(a.bid->cost) + ", task '" +
                             a.bid->task_id + "')");
      continue;
    }
    out.bids.push_back(std::move(*a.bid));
  }
  return out;
}

}  // namespace

std::optional<Bid> single_award(const std::vector<Bid>& bids) {
  std::vector<Bid> held;
  std::copy_if(bids.begin(), bids.end(), std::back_inserter(held), [](const Bid& b) { return b.held; });
  return joint_award({held.empty() ? bids : held}).front();
}

void Auctioneer::void_unstarted(AuctionOutcome& out, const std::vector<std::string>& failed, Time t) {
  if (!out.winner || failed.empty()) return;
  // A winner that died (or could not start) since it bid: nothing of the task stays held.
  std::string names;
  for (const auto& f : failed) names += " " + f;
  out.refusals.push_back(out.winner->bidder + ": won, but these members did not start:" + names);
  market_.release_task(out.task_id, t, out.winner->round);
  out.winner.reset();
}

Result<AuctionOutcome> Auctioneer::run(const TaskSpec& task, Time t, const std::set<std::string>& excluded) {
  COMUTAR_RETURN_IF_ERROR(open_tasks({task}));
  (void)market_.take_message_count(task.id);
  auto answers = market_.collect_bids(task, t, excluded);
  AuctionOutcome out = sort_answers(task, answers, excluded);
  out.winner = single_award(out.bids);
  void_unstarted(out, market_.award(task.id, out.winner, t), t);
  out.messages = market_.take_message_count(task.id);
  close_tasks({out});
  return out;
}

Result<std::vector<AuctionOutcome>> Auctioneer::run_round(const std::vector<TaskSpec>& tasks, Time t,
                                                          const std::set<std::string>& excluded) {
  if (tasks.size() == 1) {
    COMUTAR_ASSIGN_OR_RETURN(auto one, run(tasks.front(), t, excluded));
    return std::vector<AuctionOutcome>{std::move(one)};
  }
  std::vector<AuctionOutcome> outs;
  if (tasks.empty()) return outs;
  COMUTAR_RETURN_IF_ERROR(open_tasks(tasks));
  auto answers = market_.collect_round(tasks, t, excluded);
  answers.tasks.resize(tasks.size());
  std::vector<std::vector<Bid>> bids;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    outs.push_back(sort_answers(tasks[k], answers.tasks[k], excluded));
    bids.push_back(outs.back().bids);
  }
  const auto winners = joint_award(bids);
  Market::Awards awards;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    outs[k].winner = winners[k];
    awards.emplace_back(tasks[k].id, winners[k]);
  }
  auto failed = market_.award_round(answers.round, awards, t);
  const std::size_t messages = market_.take_message_count(answers.round);
  for (AuctionOutcome& out : outs) {
    void_unstarted(out, failed[out.task_id], t);
    out.messages = messages;
    out.round_tasks = tasks.size();
  }
  close_tasks(outs);
  return outs;
}

std::size_t Auctioneer::Rounds::allocated() const {
  return static_cast<std::size_t>(
      std::count_if(tasks.begin(), tasks.end(), [](const AuctionOutcome& o) { return o.winner.has_value(); }));
}

Result<Auctioneer::Rounds> Auctioneer::run_rounds(const std::vector<TaskSpec>& tasks, Time t, std::size_t max_rounds,
                                                  const std::set<std::string>& excluded) {
  Rounds out;
  out.tasks.resize(tasks.size());
  std::vector<std::size_t> left(tasks.size());
  for (std::size_t k = 0; k < tasks.size(); ++k) left[k] = k;
  while (!left.empty() && out.rounds < max_rounds) {
    std::vector<TaskSpec> specs;
    for (std::size_t k : left) specs.push_back(tasks[k]);
    COMUTAR_ASSIGN_OR_RETURN(auto outs, run_round(specs, t, excluded));
    ++out.rounds;
    out.messages += outs.empty() ? 0 : outs.front().messages;
    std::vector<std::size_t> again;
    for (std::size_t i = 0; i < left.size(); ++i) {
      if (!outs[i].winner) again.push_back(left[i]);
      out.tasks[left[i]] = std::move(outs[i]);
    }
    if (again.size() == left.size()) break;  // nobody could take any of them
    left = std::move(again);
  }
  return out;
}

std::map<std::string, Bid> Auctioneer::awarded() const {
  MutexLock lock(mutex_);
  return awarded_;
}

void Auctioneer::release(const std::string& task_id, Time t, const std::string& round) {
  std::string which = round;
  {
    MutexLock lock(mutex_);
    if (auto it = awarded_.find(task_id); which.empty() && it != awarded_.end()) which = it->second.round;
    awarded_.erase(task_id);
  }
  market_.release_task(task_id, t, which);
}

}  // namespace comutar
