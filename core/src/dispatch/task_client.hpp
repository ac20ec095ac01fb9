// The task service from the client's side, over DDS: what `comutar task` and any other program
// of ours use to submit, cancel and list. A request is sent again every half second until a
// dispatcher answers it (a dispatcher answers a request id it has seen with the same reply), so
// a request sent before discovery completed is not lost.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dataplane/data_plane.hpp"

namespace comutar {

class TaskClient {
 public:
  // `requester` names this client in requests ("cli-4242"). One client per participant: it
  // takes the participant's reply and table callbacks.
  static Result<TaskClient> create(DataPlane& plane, std::string requester);
  // The reply, or an error when no dispatcher answered within `timeout` seconds.
  Result<TaskReplyMessage> request(TaskRequestMessage request, double timeout);
  // Every task in the table: a LIST request, then the table's entries until there are as many
  // as the dispatcher said (late entries, as TRANSIENT_LOCAL delivers them).
  Result<std::vector<TaskStatusMessage>> table(double timeout);
  // Every table entry as it comes, on a DDS thread (must not block); an empty callback unsets,
  // and once it returns the old one is not running and will not be called.
  void on_status(std::function<void(const TaskStatusMessage&)> callback);

  struct Inbox;  // what the callbacks collect (task_client.cpp)

 private:
  TaskClient(TaskTopics* topics, std::string requester, std::shared_ptr<Inbox> inbox)
      : topics_(topics), requester_(std::move(requester)), inbox_(std::move(inbox)) {}
  TaskTopics* topics_;
  std::string requester_;
  std::shared_ptr<Inbox> inbox_;  // shared with the callbacks, which DDS may call after the client is gone
  std::size_t next_ = 1;
};

}  // namespace comutar
