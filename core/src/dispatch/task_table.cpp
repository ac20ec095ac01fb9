#include "dispatch/task_table.hpp"

#include "distributed/dds_market.hpp"

namespace comutar {

TaskRecord record_of(const TaskStatusMessage& s) {
  TaskRecord r;
  auto params = params_from_json(s.params_json);
  r.spec = TaskSpec{s.task_id, s.kind, params ? *params : Parameters{}};
  r.inserted = s.at;
  r.submitted = s.submitted;
  r.state = state_from_name(s.state).value_or(TaskRecord::State::kPending);
  if (const auto slash = s.lead.find('/'); slash != std::string::npos) {
    r.holder = Bid{s.task_id, s.lead.substr(0, slash), s.lead.substr(slash + 1), s.coalition, s.cost, s.round, true};
  }
  r.progress = s.progress;
  r.checkpoint = s.progress;
  r.allocations = s.allocations;
  r.gave_up.insert(s.gave_up.begin(), s.gave_up.end());
  r.reason = s.reason;
  if (r.state == TaskRecord::State::kCompleted) r.completed_at = s.updated;
  return r;
}

}  // namespace comutar
