// A task as the task service shows it in JSON, the same for `comutar task --json` and the HTTP
// API (docs/schemas/tasks.openapi.json): id, kind, state, coalition, progress, lead,
// allocations, at, submitted, updated, reason, dispatcher, params, and with `history` its steps.
#pragma once

#include <nlohmann/json.hpp>

#include "dataplane/task_messages.hpp"
#include "manifest/manifest.hpp"

namespace comutar {

nlohmann::json task_to_json(const TaskStatusMessage& status, bool history);
// A task entry as the request that submits it.
TaskRequestMessage submission_of(const TaskEntry& entry);

}  // namespace comutar
