// The task service's store: every task and every step of its life in one SQLite file, written
// before the dispatcher acknowledges or acts on it (WAL, synchronous=FULL: a step returned is on
// disk). One dispatcher per file: the store holds SQLite's exclusive lock while open.
//
// Schema (version 1, PRAGMA user_version; PRAGMA application_id 0x434d5452, "CMTR"):
//   meta(key PRIMARY KEY, value)      epoch (unix s of the mission clock's zero), created_by, boots
//   tasks(id PRIMARY KEY, kind, params, at, state, holder, progress, allocations, gave_up,
//         reason, completed_at, submitted, updated)        the task as it is now
//   transitions(seq PRIMARY KEY AUTOINCREMENT, task_id, t, wall, what, state, detail)
//                                                          every step, in order
// A file that is not SQLite, a SQLite file of another application, a newer schema, or a file
// that fails SQLite's quick_check is refused with a clear error and left as it is.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "allocation/task_supervisor.hpp"
#include "comutar/result.hpp"

namespace comutar {

struct StoredTransition {
  std::int64_t seq = 0;
  TaskEvent event;
  std::string state;  // the task's state after it (pending, announced, running, ...)
  std::string wall;   // UTC, ISO 8601, when it was written
};

class TaskStore {
 public:
  static constexpr int kSchemaVersion = 1;
  static constexpr std::int32_t kApplicationId = 0x434d5452;

  // Opens `file`, creating it (and its schema) when it does not exist or is empty.
  static Result<std::unique_ptr<TaskStore>> open(const std::filesystem::path& file);
  ~TaskStore();
  TaskStore(const TaskStore&) = delete;
  TaskStore& operator=(const TaskStore&) = delete;

  // One transaction: the task's row as `record` is now, and the step `event`; on disk when it
  // returns. The first step of a task inserts its row.
  Status write(const TaskRecord& record, const TaskEvent& event);
  // Many steps in one transaction (a burst of events in one tick), each as `write` would.
  Status write_all(const std::vector<std::pair<TaskRecord, TaskEvent>>& steps);
  bool contains(const std::string& task_id) const;
  std::size_t count() const;
  // Every task, in the order they were submitted.
  Result<std::vector<TaskRecord>> tasks() const;
  // A task's steps in order (every task's when `task_id` is empty).
  Result<std::vector<StoredTransition>> transitions(const std::string& task_id = {}) const;
  // Unix seconds at mission time 0: the dispatcher's clock is now - epoch, across restarts.
  double epoch() const { return epoch_; }
  // A standby's empty store takes the active dispatcher's mission clock (its epoch); refused
  // once the store holds a task.
  Status adopt_epoch(double epoch);
  // How many times the store was opened, this time included (names a dispatcher's incarnation).
  std::int64_t boot() const { return boot_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  struct Db;
  TaskStore(std::filesystem::path file, std::unique_ptr<Db> db);
  Status prepare();
  Status write_locked(const TaskRecord& record, const TaskEvent& event);
  std::filesystem::path file_;
  std::unique_ptr<Db> db_;
  double epoch_ = 0.0;
  std::int64_t boot_ = 0;
};

// A Bid as the store and the task table keep it (JSON), and back.
std::string holder_to_json(const Bid& bid);
Result<Bid> holder_from_json(const std::string& text);

}  // namespace comutar
