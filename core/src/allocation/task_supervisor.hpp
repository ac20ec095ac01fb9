// The life of a scenario's tasks under "allocation": "auction" (paper §III-E), the same in the
// embedded and the distributed mode: each task is inserted at its time and auctioned (again every
// second while nobody can take it; the tasks due at the same time share one joint round); while it runs it is watched: a coalition member that is gone,
// failed or silent makes the coalition re-form (the task is auctioned again); a task whose
// progress stalls for give_up_after is given up and what remains auctioned among the other
// robots; a finished task releases its coalition. How members and progress are seen is the
// mode's business (TaskObserver): the robots themselves in process, their reports over DDS.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "allocation/auction.hpp"
#include "manifest/manifest.hpp"

namespace comutar {

struct TaskRecord {
  TaskSpec spec;
  double inserted = 0.0;
  enum class State { kWaiting, kPending, kRunning, kCompleted } state = State::kWaiting;
  std::optional<Bid> holder;
  double progress = 0.0;  // of the current holder
  double improved_at = 0.0;
  double next_try = 0.0;
  std::optional<double> completed_at;
  std::set<std::string> gave_up;  // robots that gave it up
  std::size_t allocations = 0;
  std::string last_refusal;  // a retry that ends the same way is not logged again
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
  bool all_completed() const;

 private:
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
};

}  // namespace comutar
