// The life of a scenario's tasks under "allocation": "auction" (paper §III-E), the same in the
// embedded and the distributed mode: each task is inserted at its time and auctioned (again every
// second while nobody can take it; the tasks due at the same time share one joint round); while it runs it is watched: a coalition member that is gone,
// failed or silent makes the coalition re-form (the task is auctioned again); a task whose
// progress stalls for give_up_after is given up and what remains auctioned among the other
// robots; a finished task releases its coalition. How members and progress are seen is the
// mode's business (TaskObserver): the robots themselves in process, their reports over DDS.
#pragma once

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "allocation/auction.hpp"
#include "manifest/manifest.hpp"

namespace comutar {

struct TaskRecord {
  TaskSpec spec;
  double inserted = 0.0;
  double submitted = 0.0;  // when it was handed to the supervisor (the task service's)
  // kWaiting: not due yet; kPending: announced, nobody took it yet (retried every second);
  // kRunning: a coalition holds it; the other three are final.
  enum class State { kWaiting, kPending, kRunning, kCompleted, kFailed, kCancelled } state = State::kWaiting;
  std::optional<Bid> holder;
  double progress = 0.0;  // of the current holder
  double improved_at = 0.0;
  double next_try = 0.0;
  std::optional<double> completed_at;
  std::set<std::string> gave_up;  // robots that gave it up
  std::size_t allocations = 0;
  std::string last_refusal;  // a retry that ends the same way is not logged again
  double announced_at = 0.0;  // when it was last announced with nobody holding it
  bool started = false;       // its holder reported on it (the "running" event was said)
  double checkpoint = 0.0;    // the progress last said as an event, in tenths
  std::string reason;         // why it failed, was cancelled, or was last re-auctioned
  bool final() const { return state == State::kCompleted || state == State::kFailed || state == State::kCancelled; }
};

// The names the task service shows: pending, announced, running, completed, failed, cancelled.
const char* state_name(TaskRecord::State state) noexcept;
std::optional<TaskRecord::State> state_from_name(std::string_view name) noexcept;

// One step in a task's life, as the task service stores it: `what` is one of submitted,
// announced, allocated (detail: the coalition), running (its holder's first report), progress
// (every further tenth), failed (detail: why; the task is re-auctioned unless it is final),
// given up, cancelled, completed.
struct TaskEvent {
  std::string task_id;
  Time t = 0.0;
  std::string what;
  std::string detail;
};

class TaskObserver {
 public:
  virtual ~TaskObserver() = default;
  // Ok while the holder's coalition can go on; otherwise an error saying why (a member gone,
  // failed, or silent for longer than `stale_after`).
  virtual Status intact(const Bid& holder, Time t, double stale_after) = 0;
  // The holder's progress on the task in [0, 1], if known.
  virtual std::optional<double> progress(const Bid& holder, Time t) = 0;
  // What is left of the task if the holder gives it up.
  virtual Parameters remaining(const Bid& holder, const TaskSpec& task) = 0;
  // How many robots may bid (when all of them gave a task up, they may all try again).
  virtual std::size_t robots() const = 0;
  // Whether a robot that lost the task may not know it yet (its lease has not lapsed): the task
  // is not awarded again before (fencing, docs/faults.md). Never, in one process.
  virtual bool fenced(const std::string& /*task_id*/) const { return false; }
};

// One line per task (completed when and by whom, or how far its holder got; allocations; who
// gave it up), then "all tasks completed: total T s" or "not every task completed".
std::vector<std::string> task_summary(const std::vector<TaskRecord>& records);

class TaskSupervisor {
 public:
  TaskSupervisor(Auctioneer& auctioneer, TaskObserver& observer, const std::vector<TaskEntry>& tasks,
                 SupervisionSpec supervision);
  // Inserts the tasks due at t, retries pending ones, supervises running ones; returns what
  // happened, one line per event.
  std::vector<std::string> tick(Time t);
  // A robot leaves cleanly: every running task with a member on it is re-auctioned over what
  // remains. `release` is called first for each such task on the leaving robot.
  std::vector<std::string> robot_leaves(const std::string& robot, Time t,
                                        const std::function<void(const std::string& task)>& release = {});
  const std::vector<TaskRecord>& records() const { return records_; }
  const TaskRecord* find(const std::string& task_id) const;
  bool all_completed() const;

  // Tasks at run time (the task service). `add` refuses an empty id or one already known;
  // the task is inserted at max(entry.at, t), submitted at t. `cancel` stops a task that is not final: its
  // coalition releases it. `restore` puts back a record as a store kept it (a restarted
  // dispatcher): a running one is watched again, and re-auctioned if its coalition is gone.
  Status add(const TaskEntry& entry, Time t);
  Status cancel(const std::string& task_id, Time t, const std::string& why);
  Status restore(TaskRecord record);
  // Called for every event, after the record changed (on the thread that calls tick/add/cancel).
  void on_event(std::function<void(const TaskRecord&, const TaskEvent&)> callback) { on_event_ = std::move(callback); }
  // Called for every auction round it logs (an award, or a refusal that differs from the last
  // one of the task: a retry every second that ends the same way is not), on the same thread.
  using AuctionCallback = std::function<void(const TaskRecord&, const AuctionOutcome&, Time)>;
  void on_auction(AuctionCallback callback) { on_auction_ = std::move(callback); }

 private:
  void emit(const TaskRecord& r, Time t, const std::string& what, const std::string& detail = {});
  TaskRecord* find_mutable(const std::string& task_id);
  // A task nobody took for fail_after seconds fails (a final state).
  bool fails_unallocated(TaskRecord& r, Time t, const std::string& why, std::vector<std::string>& log);
  void watch(TaskRecord& r, Time t, std::vector<std::string>& log);
  void allocate(TaskRecord& r, Time t, std::vector<std::string>& log);
  // The tasks due at t, in joint rounds (one per set of excluded robots).
  void allocate_together(const std::vector<TaskRecord*>& due, Time t, std::vector<std::string>& log);
  // Records an auction's outcome (or the error that refused it) and logs it.
  void settle(TaskRecord& r, Time t, const std::string& error, const AuctionOutcome* out, std::vector<std::string>& log);
  std::set<std::string> excluded_for(TaskRecord& r) const;
  void reauction(TaskRecord& r, Time t, std::vector<std::string>& log);
  Auctioneer& auctioneer_;
  TaskObserver& observer_;
  SupervisionSpec supervision_;
  std::vector<TaskRecord> records_;
  std::function<void(const TaskRecord&, const TaskEvent&)> on_event_;
  AuctionCallback on_auction_;
};

}  // namespace comutar
