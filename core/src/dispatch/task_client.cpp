#include "dispatch/task_client.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include "model/format.hpp"
#include "model/sync.hpp"

namespace comutar {

namespace {

using SteadyClock = std::chrono::steady_clock;

SteadyClock::time_point after(double seconds) {
  return SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

// What the callbacks collect.
struct TaskClient::Inbox {
  Mutex mutex;
  std::condition_variable changed;
  std::map<std::string, TaskReplyMessage> replies COMUTAR_GUARDED_BY(mutex);
  std::map<std::string, TaskStatusMessage> table COMUTAR_GUARDED_BY(mutex);
  std::vector<std::string> order COMUTAR_GUARDED_BY(mutex);
  Mutex watcher_mutex;  // held while the watcher runs
  std::function<void(const TaskStatusMessage&)> watcher COMUTAR_GUARDED_BY(watcher_mutex);
};

namespace {

std::shared_ptr<TaskClient::Inbox> listen(TaskTopics& topics) {
  auto inbox = std::make_shared<TaskClient::Inbox>();
  topics.on_reply([inbox](const TaskReplyMessage& r) {
    MutexLock lock(inbox->mutex);
    inbox->replies.emplace(r.request_id, r);
    inbox->changed.notify_all();
  });
  topics.on_status([inbox](const TaskStatusMessage& s) {
    {
      MutexLock lock(inbox->mutex);
      if (inbox->table.count(s.task_id) == 0) inbox->order.push_back(s.task_id);
      inbox->table[s.task_id] = s;
      inbox->changed.notify_all();
    }
    MutexLock lock(inbox->watcher_mutex);
    if (inbox->watcher) inbox->watcher(s);
  });
  return inbox;
}

}  // namespace

Result<TaskClient> TaskClient::create(DataPlane& plane, std::string requester) {
  COMUTAR_ASSIGN_OR_RETURN(TaskTopics * topics, plane.tasks());
  return TaskClient(topics, std::move(requester), listen(*topics));
}

Result<TaskReplyMessage> TaskClient::request(TaskRequestMessage request, double timeout) {
  request.requester = requester_;
  if (request.request_id.empty()) request.request_id = requester_ + "/" + std::to_string(next_++);
  Inbox* inbox = inbox_.get();
  const auto give_up = after(timeout);
  while (SteadyClock::now() < give_up) {
    if (topics_->request_readers() > 0) COMUTAR_RETURN_IF_ERROR(topics_->send_request(request));
    const auto resend = std::min(give_up, after(0.5));
    MutexLock lock(inbox->mutex);
    if (lock.wait_until(inbox->changed, resend, [&] {
          inbox->mutex.assert_held();
          return inbox->replies.count(request.request_id) != 0;
        })) {
      return inbox->replies.at(request.request_id);
    }
  }
  return Error(ErrorCode::kNotFound, "no dispatcher answered within " + format_number(timeout) + " s");
}

void TaskClient::on_status(std::function<void(const TaskStatusMessage&)> callback) {
  MutexLock lock(inbox_->watcher_mutex);
  inbox_->watcher = std::move(callback);
}

Result<std::vector<TaskStatusMessage>> TaskClient::table(double timeout) {
  const auto give_up = after(timeout);
  TaskRequestMessage list;
  list.op = TaskOp::kList;
  COMUTAR_ASSIGN_OR_RETURN(TaskReplyMessage reply, request(list, timeout));
  Inbox* inbox = inbox_.get();
  MutexLock lock(inbox->mutex);
  const bool all = lock.wait_until(inbox->changed, std::max(give_up, after(1.0)), [&] {
    inbox->mutex.assert_held();
    return inbox->table.size() >= reply.tasks;
  });
  if (!all) {
    return Error(ErrorCode::kNotFound, "the task table shows " + std::to_string(inbox->table.size()) + " of the " +
                                           std::to_string(reply.tasks) + " task(s) " + reply.dispatcher + " holds");
  }
  std::vector<TaskStatusMessage> out;
  for (const std::string& id : inbox->order) out.push_back(inbox->table.at(id));
  std::stable_sort(out.begin(), out.end(), [](const TaskStatusMessage& a, const TaskStatusMessage& b) {
    return a.submitted < b.submitted;
  });
  return out;
}

}  // namespace comutar
