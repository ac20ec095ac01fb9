#include "allocation/task_supervisor.hpp"

#include <algorithm>
#include <map>

#include "model/format.hpp"

namespace comutar {

TaskSupervisor::TaskSupervisor(Auctioneer& auctioneer, TaskObserver& observer, const std::vector<TaskEntry>& tasks,
                               SupervisionSpec supervision)
    : auctioneer_(auctioneer), observer_(observer), supervision_(supervision) {
  std::vector<TaskEntry> ordered = tasks;
  std::stable_sort(ordered.begin(), ordered.end(), [](const TaskEntry& a, const TaskEntry& b) { return a.at < b.at; });
  for (const TaskEntry& e : ordered) {
    TaskRecord r;
    r.spec = TaskSpec{e.id, e.kind, Parameters(e.params)};
    r.inserted = e.at;
    records_.push_back(std::move(r));
  }
}

bool TaskSupervisor::all_completed() const {
  return !records_.empty() && std::all_of(records_.begin(), records_.end(), [](const TaskRecord& r) {
    return r.state == TaskRecord::State::kCompleted;
  });
}

std::set<std::string> TaskSupervisor::excluded_for(TaskRecord& r) const {
  // Once every robot has given the task up, they may all try again.
  if (!r.gave_up.empty() && r.gave_up.size() >= observer_.robots()) r.gave_up.clear();
  std::set<std::string> excluded = r.gave_up;
  if (!supervision_.multitask) {
    for (const TaskRecord& other : records_) {
      if (&other != &r && other.state == TaskRecord::State::kRunning && other.holder) excluded.insert(other.holder->bidder);
    }
  }
  return excluded;
}

void TaskSupervisor::allocate(TaskRecord& r, Time t, std::vector<std::string>& log) {
  const std::set<std::string> excluded = excluded_for(r);
  auto out = auctioneer_.run(r.spec, t, excluded);
  if (!out) {
    settle(r, t, out.error().message(), nullptr, log);
  } else {
    settle(r, t, {}, &*out, log);
  }
}

void TaskSupervisor::allocate_together(const std::vector<TaskRecord*>& due, Time t, std::vector<std::string>& log) {
  if (!supervision_.multitask) {  // one task per robot: each round must see the winners of the last
    for (TaskRecord* r : due) allocate(*r, t, log);
    return;
  }
  // Tasks that exclude the same robots share a joint round; a task alone has a round of its own.
  std::map<std::set<std::string>, std::vector<TaskRecord*>> groups;
  std::vector<std::set<std::string>> order;
  for (TaskRecord* r : due) {
    auto excluded = excluded_for(*r);
    if (groups.count(excluded) == 0) order.push_back(excluded);
    groups[excluded].push_back(r);
  }
  for (const auto& excluded : order) {
    const auto& group = groups[excluded];
    std::vector<TaskSpec> specs;
    for (TaskRecord* r : group) specs.push_back(r->spec);
    auto outs = auctioneer_.run_round(specs, t, excluded);
    for (std::size_t k = 0; k < group.size(); ++k) {
      if (!outs) {
        settle(*group[k], t, outs.error().message(), nullptr, log);
      } else {
        settle(*group[k], t, {}, &(*outs)[k], log);
      }
    }
  }
}

void TaskSupervisor::settle(TaskRecord& r, Time t, const std::string& error, const AuctionOutcome* out,
                            std::vector<std::string>& log) {
  std::string line = "t=" + format_fixed(t) + " auction " + r.spec.id + " (" + r.spec.kind + "): ";
  r.next_try = t + 1.0;
  if (out == nullptr) {
    line += "refused (" + error + ")";
    r.state = TaskRecord::State::kPending;
  } else if (!out->winner) {
    std::string why;
    for (const auto& w : out->refusals) why += " (" + w + ")";
    if (why.empty()) why = " (no robot on the market)";
    r.state = TaskRecord::State::kPending;
    if (why == r.last_refusal) return;  // retried every second; said once
    r.last_refusal = why;
    line += "no bid" + why + "; retried every second";
  } else {
    line += "won by " + out->winner->bidder + "/" + out->winner->instance + " at cost " + format_fixed(out->winner->cost, 2) + ", " +
            std::to_string(out->bids.size()) + " bid(s), " + std::to_string(out->messages) + " messages" +
            (out->round_tasks > 1 ? " (a joint round of " + std::to_string(out->round_tasks) + " tasks)" : "") + ", coalition";
    for (const auto& m : out->winner->coalition) line += " " + m;
    r.state = TaskRecord::State::kRunning;
    r.holder = out->winner;
    r.progress = 0.0;
    r.improved_at = t;
    r.last_refusal.clear();
    ++r.allocations;
  }
  log.push_back(line);
}

void TaskSupervisor::reauction(TaskRecord& r, Time t, std::vector<std::string>& log) {
  auctioneer_.release(r.spec.id, t);
  r.holder.reset();
  allocate(r, t, log);
}

std::vector<std::string> TaskSupervisor::robot_leaves(const std::string& robot, Time t,
                                                      const std::function<void(const std::string&)>& release) {
  std::vector<std::string> log;
  for (TaskRecord& r : records_) {
    if (r.state != TaskRecord::State::kRunning || !r.holder) continue;
    const bool member = std::any_of(r.holder->coalition.begin(), r.holder->coalition.end(),
                                    [&](const std::string& m) { return m.rfind(robot + "/", 0) == 0; });
    if (!member) continue;
    r.spec.params = observer_.remaining(*r.holder, r.spec);
    if (release) release(r.spec.id);
    log.push_back("t=" + format_fixed(t) + " task " + r.spec.id + ": a member left; what remains is re-auctioned");
    reauction(r, t, log);
  }
  return log;
}

std::vector<std::string> TaskSupervisor::tick(Time t) {
  std::vector<std::string> log;
  const SupervisionSpec& sv = supervision_;
  using State = TaskRecord::State;
  // Every task due now (inserted, or retried) is auctioned at once: one joint round.
  std::vector<TaskRecord*> due;
  for (TaskRecord& r : records_) {
    if ((r.state == State::kWaiting && r.inserted <= t + 1e-9) || (r.state == State::kPending && t + 1e-9 >= r.next_try)) {
      due.push_back(&r);
    }
  }
  if (!due.empty()) allocate_together(due, t, log);
  for (TaskRecord& r : records_) {
    if (r.state != State::kRunning || !r.holder) continue;
    if (Status intact = observer_.intact(*r.holder, t, sv.stale_after); !intact.ok()) {
      log.push_back("t=" + format_fixed(t) + " task " + r.spec.id + ": " + intact.message() + "; the coalition re-forms");
      r.spec.params = observer_.remaining(*r.holder, r.spec);
      reauction(r, t, log);
      continue;
    }
    const double p = observer_.progress(*r.holder, t).value_or(r.progress);
    if (p >= 1.0 - 1e-9) {
      r.state = State::kCompleted;
      r.completed_at = t;
      r.progress = 1.0;
      log.push_back("t=" + format_fixed(t) + " task " + r.spec.id + " completed by " + r.holder->bidder + "/" + r.holder->instance);
      auctioneer_.release(r.spec.id, t);
      continue;
    }
    if (p > r.progress + sv.min_progress) {
      r.progress = p;
      r.improved_at = t;
    } else if (sv.give_up_after > 0 && t - r.improved_at > sv.give_up_after) {
      const Parameters rest = observer_.remaining(*r.holder, r.spec);
      log.push_back("t=" + format_fixed(t) + " task " + r.spec.id + ": " + r.holder->bidder + " made no progress for " +
                    format_fixed(t - r.improved_at) + " s at " + format_fixed(100 * p, 0) + "%; it gives the task up for re-auction");
      r.gave_up.insert(r.holder->bidder);
      r.spec.params = rest;
      reauction(r, t, log);
    }
  }
  return log;
}

std::vector<std::string> task_summary(const std::vector<TaskRecord>& records) {
  std::vector<std::string> lines;
  double total = 0.0;
  bool all = true;
  for (const TaskRecord& r : records) {
    std::string line = "task " + r.spec.id + ": ";
    if (r.completed_at) {
      line += "completed at t=" + format_fixed(*r.completed_at) + " by " + r.holder->bidder;
      total = std::max(total, *r.completed_at);
    } else {
      all = false;
      line += "not completed (" + format_fixed(100 * r.progress, 0) + "% by its current holder)";
    }
    line += ", allocated " + std::to_string(r.allocations) + " time(s)";
    if (!r.gave_up.empty()) line += ", given up by " + *r.gave_up.begin();
    lines.push_back(std::move(line));
  }
  lines.push_back(all ? "all tasks completed: total " + format_fixed(total) + " s" : "not every task completed");
  return lines;
}

}  // namespace comutar
