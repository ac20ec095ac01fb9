#include "dispatch/task_json.hpp"

#include <variant>

namespace comutar {

using json = nlohmann::json;

json task_to_json(const TaskStatusMessage& s, bool history) {
  json params = json::parse(s.params_json, nullptr, false);
  json j{{"id", s.task_id},
         {"kind", s.kind},
         {"state", s.state},
         {"coalition", s.coalition},
         {"progress", s.progress},
         {"lead", s.lead},
         {"allocations", s.allocations},
         {"gave_up", s.gave_up},
         {"at", s.at},
         {"submitted", s.submitted},
         {"updated", s.updated},
         {"reason", s.reason},
         {"dispatcher", s.dispatcher},
         {"params", params.is_discarded() ? json::object() : params}};
  if (history) {
    j["history"] = json::array();
    for (const auto& step : s.history) {
      j["history"].push_back({{"t", step.t}, {"what", step.what}, {"state", step.state}, {"detail", step.detail}});
    }
  }
  return j;
}

TaskRequestMessage submission_of(const TaskEntry& entry) {
  TaskRequestMessage r;
  r.op = TaskOp::kSubmit;
  r.task_id = entry.id;
  r.kind = entry.kind;
  r.at = entry.at;
  json params = json::object();
  for (const auto& [name, value] : entry.params) {
    std::visit([&, n = name](const auto& v) { params[n] = v; }, value);
  }
  r.params_json = params.dump();
  return r;
}

}  // namespace comutar
