#include "dds/task_codec.hpp"

#include <array>
#include <cstdint>
#include <string_view>

#include "dds/wire_limits.hpp"

namespace comutar {

namespace {

constexpr std::array<std::string_view, 6> kStates{"pending", "announced", "running", "completed", "failed", "cancelled"};

std::optional<msg::TaskState> state_to_wire(std::string_view name) {
  for (std::size_t i = 0; i < kStates.size(); ++i) {
    if (kStates[i] == name) return static_cast<msg::TaskState>(i);
  }
  return std::nullopt;
}

std::optional<std::string> state_from_wire(msg::TaskState s) {
  const auto i = static_cast<std::size_t>(s);
  if (i >= kStates.size()) return std::nullopt;
  return std::string(kStates[i]);
}

}  // namespace

msg::TaskRequest to_wire(const TaskRequestMessage& r) {
  msg::TaskRequest m;
  m.request_id(r.request_id);
  m.requester(r.requester);
  m.op(r.op == TaskOp::kSubmit ? msg::SUBMIT : r.op == TaskOp::kCancel ? msg::CANCEL : msg::LIST);
  m.task_id(r.task_id);
  m.task_kind(r.kind);
  m.params_json(r.params_json);
  m.at(r.at);
  return m;
}

std::optional<TaskRequestMessage> from_wire(const msg::TaskRequest& m) {
  TaskRequestMessage r;
  switch (m.op()) {
    case msg::SUBMIT: r.op = TaskOp::kSubmit; break;
    case msg::CANCEL: r.op = TaskOp::kCancel; break;
    case msg::LIST: r.op = TaskOp::kList; break;
    default: return std::nullopt;
  }
  r.request_id = m.request_id();
  r.requester = m.requester();
  r.task_id = m.task_id();
  r.kind = m.task_kind();
  r.params_json = m.params_json();
  r.at = m.at();
  return r;
}

msg::TaskReply to_wire(const TaskReplyMessage& r) {
  msg::TaskReply m;
  m.recipient(r.recipient);
  m.dispatcher(r.dispatcher);
  m.request_id(r.request_id);
  m.accepted(r.accepted);
  m.task_id(r.task_id);
  m.error(r.error);
  m.tasks(r.tasks);
  m.now(r.now);
  return m;
}

TaskReplyMessage from_wire(const msg::TaskReply& m) {
  return TaskReplyMessage{m.recipient(), m.dispatcher(), m.request_id(), m.accepted(), m.task_id(), m.error(), m.tasks(), m.now()};
}

std::optional<msg::TaskStatus> to_wire(const TaskStatusMessage& s) {
  const auto state = state_to_wire(s.state);
  if (!state) return std::nullopt;
  msg::TaskStatus m;
  m.task_id(s.task_id);
  m.task_kind(s.kind);
  m.params_json(s.params_json);
  m.at(s.at);
  m.submitted(s.submitted);
  m.state(*state);
  m.lead(s.lead);
  m.coalition(s.coalition);
  m.round(s.round);
  m.cost(s.cost);
  m.progress(s.progress);
  m.allocations(s.allocations);
  m.gave_up(s.gave_up);
  m.reason(s.reason);
  m.dispatcher(s.dispatcher);
  m.updated(s.updated);
  for (const auto& step : s.history) {
    const auto after = state_to_wire(step.state);
    if (!after) return std::nullopt;
    msg::TaskStep w;
    w.t(step.t);
    w.what(step.what);
    w.state(*after);
    w.detail(step.detail);
    m.history().push_back(std::move(w));
  }
  // The table's entries are bounded (dds/wire_limits.cpp): the oldest steps go first; the store
  // keeps them all.
  static const std::uint32_t limit = dds::wire_limit(msg::TaskStatusPubSubType().getName());
  while (!m.history().empty() && msg::TaskStatus::getCdrSerializedSize(m) > limit) m.history().erase(m.history().begin());
  return m;
}

std::optional<TaskStatusMessage> from_wire(const msg::TaskStatus& m) {
  const auto state = state_from_wire(m.state());
  if (!state) return std::nullopt;
  TaskStatusMessage s;
  s.task_id = m.task_id();
  s.kind = m.task_kind();
  s.params_json = m.params_json();
  s.at = m.at();
  s.submitted = m.submitted();
  s.state = *state;
  s.lead = m.lead();
  s.coalition = m.coalition();
  s.round = m.round();
  s.cost = m.cost();
  s.progress = m.progress();
  s.allocations = m.allocations();
  s.gave_up = m.gave_up();
  s.reason = m.reason();
  s.dispatcher = m.dispatcher();
  s.updated = m.updated();
  for (const auto& w : m.history()) {
    const auto after = state_from_wire(w.state());
    if (!after) return std::nullopt;
    s.history.push_back({w.t(), w.what(), *after, w.detail()});
  }
  return s;
}

msg::DispatcherBeat to_wire(const DispatcherBeatMessage& b) {
  msg::DispatcherBeat m;
  m.dispatcher(b.dispatcher);
  m.active(b.active);
  m.priority(b.priority);
  m.lease(b.lease);
  m.epoch(b.epoch);
  return m;
}

DispatcherBeatMessage from_wire(const msg::DispatcherBeat& m) {
  return DispatcherBeatMessage{m.dispatcher(), m.active(), m.priority(), m.lease(), m.epoch()};
}

}  // namespace comutar
