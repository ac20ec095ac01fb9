#include "allocation/task_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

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

const char* state_name(TaskRecord::State state) noexcept {
  using State = TaskRecord::State;
  switch (state) {
    case State::kWaiting: return "pending";
    case State::kPending: return "announced";
    case State::kRunning: return "running";
    case State::kCompleted: return "completed";
    case State::kFailed: return "failed";
    case State::kCancelled: return "cancelled";
  }
  return "?";
}

std::optional<TaskRecord::State> state_from_name(std::string_view name) noexcept {
  using State = TaskRecord::State;
  for (State s : {State::kWaiting, State::kPending, State::kRunning, State::kCompleted, State::kFailed, State::kCancelled}) {
    if (name == state_name(s)) return s;
  }
  return std::nullopt;
}

const TaskRecord* TaskSupervisor::find(const std::string& task_id) const {
  auto it = std::find_if(records_.begin(), records_.end(), [&](const TaskRecord& r) { return r.spec.id == task_id; });
  return it == records_.end() ? nullptr : &*it;
}

TaskRecord* TaskSupervisor::find_mutable(const std::string& task_id) {
  return const_cast<TaskRecord*>(std::as_const(*this).find(task_id));
}

void TaskSupervisor::emit(const TaskRecord& r, Time t, const std::string& what, const std::string& detail) {
  if (on_event_) on_event_(r, TaskEvent{r.spec.id, t, what, detail});
}

Status TaskSupervisor::add(const TaskEntry& entry, Time t) {
  if (entry.id.empty()) return Error(ErrorCode::kInvalidArgument, "a task needs an id");
  if (find(entry.id) != nullptr) return Error(ErrorCode::kAlreadyExists, "task " + entry.id + " exists already");
  TaskRecord r;
  r.spec = TaskSpec{entry.id, entry.kind, Parameters(entry.params)};
  r.inserted = std::max(entry.at, t);
  r.submitted = t;
  records_.push_back(std::move(r));
  emit(records_.back(), t, "submitted", entry.kind);
  return {};
}

Status TaskSupervisor::cancel(const std::string& task_id, Time t, const std::string& why) {
  TaskRecord* r = find_mutable(task_id);
  if (r == nullptr) return Error(ErrorCode::kNotFound, "no task " + task_id);
  if (r->final()) {
    return Error(ErrorCode::kFailedPrecondition, "task " + task_id + " is " + state_name(r->state) + " already");
  }
  const bool held = r->state == TaskRecord::State::kRunning;
  r->state = TaskRecord::State::kCancelled;
  r->reason = why;
  emit(*r, t, "cancelled", why);  // said (stored) before it is acted on
  if (held) auctioneer_.release(task_id, t);
  return {};
}

Status TaskSupervisor::restore(TaskRecord record) {
  if (record.spec.id.empty()) return Error(ErrorCode::kInvalidArgument, "a task needs an id");
  if (find(record.spec.id) != nullptr) return Error(ErrorCode::kAlreadyExists, "task " + record.spec.id + " exists already");
  if (record.state == TaskRecord::State::kRunning && !record.holder) record.state = TaskRecord::State::kPending;
  records_.push_back(std::move(record));
  return {};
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
  if (r.state != TaskRecord::State::kPending) r.announced_at = t;
  if (out == nullptr) {
    line += "refused (" + error + ")";
    if (r.state != TaskRecord::State::kPending) emit(r, t, "announced", "refused: " + error);
    r.state = TaskRecord::State::kPending;
    (void)fails_unallocated(r, t, error, log);
  } else if (!out->winner) {
    std::string why;
    std::vector<std::string> refusals = out->refusals;  // in robot order: a retry that ends the same way reads the same
    std::sort(refusals.begin(), refusals.end());
    for (const auto& w : refusals) why += " (" + w + ")";
    if (why.empty()) why = " (no robot on the market)";
    const bool first = r.state != TaskRecord::State::kPending;
    r.state = TaskRecord::State::kPending;
    if (first || why != r.last_refusal) emit(r, t, "announced", "no bid:" + why);
    if (fails_unallocated(r, t, why.substr(1), log)) return;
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
    r.checkpoint = 0.0;
    r.started = false;
    r.improved_at = t;
    r.last_refusal.clear();
    ++r.allocations;
    std::string members;
    for (const auto& m : out->winner->coalition) members += (members.empty() ? "" : " ") + m;
    emit(r, t, "allocated", members);
  }
  log.push_back(line);
  if (out != nullptr && on_auction_) on_auction_(r, *out, t);
}

bool TaskSupervisor::fails_unallocated(TaskRecord& r, Time t, const std::string& why, std::vector<std::string>& log) {
  if (supervision_.fail_after <= 0 || t - r.announced_at + 1e-9 < supervision_.fail_after) return false;
  r.state = TaskRecord::State::kFailed;
  r.reason = "nobody took it within " + format_fixed(supervision_.fail_after) + " s: " + why;
  log.push_back("t=" + format_fixed(t) + " task " + r.spec.id + " failed (" + r.reason + ")");
  emit(r, t, "failed", r.reason);
  return true;
}

// The holder is withdrawn; the task goes to a new round at once, or, while a robot that lost
// it may not know yet (its lease has not lapsed), on the first tick after (fencing).
void TaskSupervisor::reauction(TaskRecord& r, Time t, std::vector<std::string>& log) {
  auctioneer_.release(r.spec.id, t);
  r.holder.reset();
  if (observer_.fenced(r.spec.id)) {
    r.state = TaskRecord::State::kPending;
    r.announced_at = t;
    r.next_try = t;
    return;
  }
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
    r.reason = robot + " left";
    emit(r, t, "failed", r.reason + "; re-auctioned");
    reauction(r, t, log);
  }
  return log;
}

std::vector<std::string> TaskSupervisor::tick(Time t) {
  std::vector<std::string> log;
  using State = TaskRecord::State;
  // Every task due now (inserted, or retried) is auctioned at once: one joint round.
  std::vector<TaskRecord*> due;
  for (TaskRecord& r : records_) {
    if ((r.state == State::kWaiting && r.inserted <= t + 1e-9) || (r.state == State::kPending && t + 1e-9 >= r.next_try)) {
      if (!observer_.fenced(r.spec.id)) due.push_back(&r);
    }
  }
  if (!due.empty()) allocate_together(due, t, log);
  for (TaskRecord& r : records_) {
    if (r.state == State::kRunning && r.holder) watch(r, t, log);
  }
  return log;
}

// A running task: its coalition intact, its progress, done, or given up.
void TaskSupervisor::watch(TaskRecord& r, Time t, std::vector<std::string>& log) {
  const SupervisionSpec& sv = supervision_;
  if (Status intact = observer_.intact(*r.holder, t, sv.stale_after); !intact.ok()) {
    log.push_back("t=" + format_fixed(t) + " task " + r.spec.id + ": " + intact.message() + "; the coalition re-forms");
    r.reason = intact.message();
    emit(r, t, "failed", r.reason + "; the coalition re-forms");
    r.spec.params = observer_.remaining(*r.holder, r.spec);
    reauction(r, t, log);
    return;
  }
  const std::optional<double> reported = observer_.progress(*r.holder, t);
  if (reported && !r.started) {
    r.started = true;
    emit(r, t, "running", r.holder->bidder + "/" + r.holder->instance);
  }
  const double p = reported.value_or(r.progress);
  if (p >= 1.0 - 1e-9) {
    r.state = TaskRecord::State::kCompleted;
    r.completed_at = t;
    r.progress = 1.0;
    log.push_back("t=" + format_fixed(t) + " task " + r.spec.id + " completed by " + r.holder->bidder + "/" + r.holder->instance);
    emit(r, t, "completed", r.holder->bidder + "/" + r.holder->instance);  // stored before the coalition lets go
    auctioneer_.release(r.spec.id, t);
    return;
  }
  if (p > r.progress + sv.min_progress) {
    r.progress = p;
    r.improved_at = t;
    if (std::floor(10 * p) > std::floor(10 * r.checkpoint)) {
      r.checkpoint = p;
      emit(r, t, "progress", format_fixed(100 * p, 0) + "%");
    }
  } else if (sv.give_up_after > 0 && t - r.improved_at > sv.give_up_after) {
    const Parameters rest = observer_.remaining(*r.holder, r.spec);
    log.push_back("t=" + format_fixed(t) + " task " + r.spec.id + ": " + r.holder->bidder + " made no progress for " +
                  format_fixed(t - r.improved_at) + " s at " + format_fixed(100 * p, 0) + "%; it gives the task up for re-auction");
    r.reason = r.holder->bidder + " made no progress for " + format_fixed(t - r.improved_at) + " s";
    emit(r, t, "given up", r.reason);
    r.gave_up.insert(r.holder->bidder);
    r.spec.params = rest;
    reauction(r, t, log);
  }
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
    } else if (r.final()) {
      all = false;
      line += std::string(state_name(r.state)) + " (" + r.reason + ")";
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
