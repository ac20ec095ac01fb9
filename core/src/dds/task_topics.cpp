#include "dds/task_topics.hpp"

#include "dds/channel.hpp"
#include "dds/task_codec.hpp"

namespace comutar::dds {

namespace {

class DdsTaskTopics final : public TaskTopics {
 public:
  bool start(fdds::DomainParticipant* p, fdds::Publisher* pub, fdds::Subscriber* sub, const WriteAccess& access) {
    access_ = access;
    using Table = Channel<msg::TaskStatus, msg::TaskStatusPubSubType>;
    constexpr auto kMessages = Table::Kind::kMessages;
    return requests_.start(p, pub, sub, kTaskRequestTopic, 1000, {}, kMessages, access.now(kTaskRequestTopic)) &&
           replies_.start(p, pub, sub, kTaskReplyTopic, 1000, {}, kMessages, access.now(kTaskReplyTopic)) &&
           table_.start(p, pub, sub, kTaskTableTopic, 1, {}, Table::Kind::kTable, access.now(kTaskTableTopic)) &&
           beats_.start(p, pub, sub, kDispatchersTopic, 16, {}, kMessages, access.now(kDispatchersTopic));
  }
  ~DdsTaskTopics() override {
    requests_.stop();
    replies_.stop();
    table_.stop();
    beats_.stop();
  }
  Status send_beat(const DispatcherBeatMessage& beat) override {
    msg::DispatcherBeat m = to_wire(beat);
    if (!beats_.write(m)) return Error(ErrorCode::kInternal, access_.why(kDispatchersTopic, "cannot publish the dispatcher beat"));
    return {};
  }
  void on_beat(std::function<void(const DispatcherBeatMessage&)> callback) override {
    if (!callback) return beats_.on_message({});
    beats_.on_message([cb = std::move(callback)](const msg::DispatcherBeat& m) { cb(from_wire(m)); });
  }

  Status send_request(const TaskRequestMessage& request) override {
    msg::TaskRequest m = to_wire(request);
    if (!requests_.write(m)) return Error(ErrorCode::kInternal, access_.why(kTaskRequestTopic, "cannot publish the task request " + request.request_id));
    return {};
  }
  void on_request(std::function<void(const TaskRequestMessage&)> callback) override {
    if (!callback) return requests_.on_message({});  // an empty one unsets: never wrapped, never called
    requests_.on_message([cb = std::move(callback)](const msg::TaskRequest& m) {
      if (auto r = from_wire(m)) cb(*r);
    });
  }
  Status send_reply(const TaskReplyMessage& reply) override {
    msg::TaskReply m = to_wire(reply);
    if (!replies_.write(m)) return Error(ErrorCode::kInternal, access_.why(kTaskReplyTopic, "cannot publish the task reply " + reply.request_id));
    return {};
  }
  void on_reply(std::function<void(const TaskReplyMessage&)> callback) override {
    if (!callback) return replies_.on_message({});
    replies_.on_message([cb = std::move(callback)](const msg::TaskReply& m) { cb(from_wire(m)); });
  }
  Status publish(const TaskStatusMessage& status) override {
    auto m = to_wire(status);
    if (!m) return Error(ErrorCode::kInvalidArgument, "task " + status.task_id + ": unknown state '" + status.state + "'");
    if (!table_.write(*m)) return Error(ErrorCode::kInternal, access_.why(kTaskTableTopic, "cannot publish the state of task " + status.task_id));
    return {};
  }
  void on_status(std::function<void(const TaskStatusMessage&)> callback) override {
    if (!callback) return table_.on_message({});
    table_.on_message([cb = std::move(callback)](const msg::TaskStatus& m) {
      if (auto s = from_wire(m)) cb(*s);
    });
  }
  // Not counting this participant's own reader or writer, when it has one.
  // Without a writer (a role not granted task requests: DDS Security) the readers are unknown:
  // one, so that the request is written and access control's refusal comes back at once.
  std::size_t request_readers() const override {
    if (!requests_.has_writer() && !access_.now(kTaskRequestTopic)) return 1;
    return requests_.matched() > 0 ? requests_.matched() - 1 : 0;
  }
  std::size_t table_writers() const override {
    const std::size_t own = table_.has_writer() ? 1 : 0;
    return table_.matched_writers() > own ? table_.matched_writers() - own : 0;
  }

 private:
  WriteAccess access_;
  Channel<msg::TaskRequest, msg::TaskRequestPubSubType> requests_;
  Channel<msg::TaskReply, msg::TaskReplyPubSubType> replies_;
  Channel<msg::TaskStatus, msg::TaskStatusPubSubType> table_;
  Channel<msg::DispatcherBeat, msg::DispatcherBeatPubSubType> beats_;
};

}  // namespace

Result<std::unique_ptr<TaskTopics>> make_task_topics(fdds::DomainParticipant* participant, fdds::Publisher* publisher,
                                                     fdds::Subscriber* subscriber, const WriteAccess& access) {
  auto topics = std::make_unique<DdsTaskTopics>();
  if (!topics->start(participant, publisher, subscriber, access)) {
    return Error(ErrorCode::kInternal, "cannot create the task service's topics");
  }
  return std::unique_ptr<TaskTopics>(std::move(topics));
}

}  // namespace comutar::dds
