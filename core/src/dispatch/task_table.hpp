// The task table (rt/comutar/tasks) read back: an entry as the supervisor's record of the task,
// for a standby's store and for a process that follows a dispatcher (the sim-server's summary).
#pragma once

#include "allocation/task_supervisor.hpp"
#include "dataplane/task_messages.hpp"

namespace comutar {

// What the entry says: spec, state, holder (from `lead`, `coalition`, `round`, `cost`), progress,
// allocations, who gave it up, the reason; a completed task completed at the entry's last step.
TaskRecord record_of(const TaskStatusMessage& status);

}  // namespace comutar
