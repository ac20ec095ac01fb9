// The task service's messages as plain structs (idl/comutar/msg/Dispatch.idl has the wire types and who
// writes each topic; docs/dispatcher.md the protocol).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "comutar/result.hpp"

namespace comutar {

inline constexpr const char* kTaskRequestTopic = "rt/comutar/tasks/request";
inline constexpr const char* kTaskReplyTopic = "rt/comutar/tasks/reply";
inline constexpr const char* kTaskTableTopic = "rt/comutar/tasks";
inline constexpr const char* kDispatchersTopic = "rt/comutar/dispatchers";

enum class TaskOp { kSubmit, kCancel, kList };

struct TaskRequestMessage {
  std::string request_id;  // "<requester>/<n>"
  std::string requester;
  TaskOp op = TaskOp::kSubmit;
  std::string task_id;
  std::string kind;
  std::string params_json = "{}";
  double at = 0.0;
};

struct TaskReplyMessage {
  std::string recipient;
  std::string dispatcher;
  std::string request_id;
  bool accepted = false;
  std::string task_id;
  std::string error;
  std::uint32_t tasks = 0;
  double now = 0.0;
};

// One task as the table shows it. `state` and each step's are the service's names: pending,
// announced, running, completed, failed, cancelled.
struct TaskStatusMessage {
  struct Step {
    double t = 0.0;
    std::string what, state, detail;
  };
  std::string task_id, kind, params_json = "{}";
  double at = 0.0;
  double submitted = 0.0;
  std::string state = "pending";
  std::string lead;
  std::vector<std::string> coalition;
  std::string round;
  double cost = 0.0;
  double progress = 0.0;
  std::uint32_t allocations = 0;
  std::vector<std::string> gave_up;
  std::string reason;
  std::string dispatcher;
  double updated = 0.0;
  std::vector<Step> history;
};

struct DispatcherBeatMessage {
  std::string dispatcher;
  bool active = false;
  std::int32_t priority = 0;
  double lease = 1.5;
  double epoch = 0.0;
};

// The task service's topics in one participant, created on its first use. Callbacks run on DDS
// threads and must not block.
class TaskTopics {
 public:
  virtual ~TaskTopics() = default;
  virtual Status send_request(const TaskRequestMessage& request) = 0;
  virtual void on_request(std::function<void(const TaskRequestMessage&)> callback) = 0;
  virtual Status send_reply(const TaskReplyMessage& reply) = 0;
  virtual void on_reply(std::function<void(const TaskReplyMessage&)> callback) = 0;
  // The task table: one instance per task id, its newest state kept for late joiners.
  virtual Status publish(const TaskStatusMessage& status) = 0;
  virtual void on_status(std::function<void(const TaskStatusMessage&)> callback) = 0;
  virtual Status send_beat(const DispatcherBeatMessage& beat) = 0;
  virtual void on_beat(std::function<void(const DispatcherBeatMessage&)> callback) = 0;
  // Dispatchers that can hear a request now (readers of the request topic matched, this
  // participant's own excluded) and writers of the task table matched with this reader.
  virtual std::size_t request_readers() const = 0;
  virtual std::size_t table_writers() const = 0;
};

}  // namespace comutar
