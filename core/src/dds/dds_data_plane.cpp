// The Fast DDS implementation of the data plane. One DomainParticipant per DataPlane, one
// Publisher and Subscriber, topics shared by the endpoints that use them.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "comutar/msg/FrameworkPubSubTypes.h"
#include "dataplane/data_plane.hpp"
#include "dds/auction_channels.hpp"
#include "dds/channel.hpp"
#include "dds/clock_topic.hpp"
#include "dds/endpoint_qos.hpp"
#include "dds/ros_discovery.hpp"
#include "dds/framework_codec.hpp"
#include "dds/message_guard.hpp"
#include "dds/participant_qos.hpp"
#include "dds/presence_book.hpp"
#include "dds/robot_state_topic.hpp"
#include "dds/recipient_filter.hpp"
#include "dds/secure_participant.hpp"
#include "dds/shm_cleaner.hpp"
#include "dds/task_topics.hpp"
#include "dds/type_bindings.hpp"
#include "model/format.hpp"

namespace comutar {

std::string output_topic(const std::string& robot, const std::string& instance, const std::string& port) {
  return "rt/" + robot + "/" + instance + "/" + port;
}

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

using dds::duration;

// A type registered with the participant, shared by the topics that carry it.
struct RegisteredType {
  fdds::TypeSupport support;
  const dds::TypeBinding* binding = nullptr;  // null for framework messages
};

class DdsDataPlane;

class DdsWriter final : public SampleWriter, public fdds::DataWriterListener {
 public:
  DdsWriter(DdsDataPlane& plane, std::string topic, const dds::TypeBinding& binding, fdds::TypeSupport support)
      : plane_(plane), topic_(std::move(topic)), binding_(binding), support_(std::move(support)),
        data_(support_->createData()) {}
  ~DdsWriter() override;
  Status write(const Sample& sample) override;
  std::size_t matched_readers() const override { return matched_.load(); }
  const std::string& topic() const override { return topic_; }
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_ = static_cast<std::size_t>(std::max(0, s.current_count));
  }

  fdds::DataWriter* writer = nullptr;

 private:
  DdsDataPlane& plane_;
  std::string topic_;
  const dds::TypeBinding& binding_;
  fdds::TypeSupport support_;
  std::atomic<std::size_t> matched_{0};
  std::mutex mutex_;
  void* data_;  // one reused sample buffer: no allocation per write
};

class DdsReader final : public SampleReader, public fdds::DataReaderListener {
 public:
  DdsReader(DdsDataPlane& plane, std::string topic, const dds::TypeBinding& binding, fdds::TypeSupport support,
            ReaderEvents events, std::optional<double> downsample)
      : plane_(plane), topic_(std::move(topic)), binding_(binding), support_(std::move(support)),
        events_(std::move(events)), downsample_(downsample), data_(support_->createData()) {}
  ~DdsReader() override;
  std::size_t matched_writers() const override { return matched_.load(); }
  const std::string& topic() const override { return topic_; }

  void on_data_available(fdds::DataReader* r) override {
    // Listener calls for one reader never overlap, so one reused buffer suffices.
    void* data = data_;
    fdds::SampleInfo info;
    while (r->take_next_sample(data, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::optional<Sample> s;
      try {
        s = binding_.from_dds(data);
      } catch (const std::exception& e) {
        if (events_.on_error) events_.on_error(topic_ + ": undecodable sample: " + e.what());
        continue;
      }
      if (!s) continue;
      // Fast DDS 2.x implements no TIME_BASED_FILTER: a slower consumer is served here.
      if (downsample_ && last_ && s->stamp() - *last_ < *downsample_ - 1e-9) continue;
      last_ = s->stamp();
      if (events_.on_sample) events_.on_sample(*s);
    }
  }
  void on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus&) override {
    if (events_.on_deadline_missed) events_.on_deadline_missed();
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    if (events_.on_liveliness) events_.on_liveliness(s.alive_count);
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched_ = static_cast<std::size_t>(std::max(0, s.current_count));
    if (events_.on_matched) events_.on_matched(s.current_count);
  }
  void on_requested_incompatible_qos(fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus& s) override {
    if (events_.on_error) {
      events_.on_error(topic_ + ": a writer offers incompatible QoS (policy id " + std::to_string(s.last_policy_id) + ")");
    }
  }

  fdds::DataReader* reader = nullptr;
  fdds::ContentFilteredTopic* filtered = nullptr;
  fdds::Topic* topic_handle = nullptr;  // acquired from the plane, released in the destructor

 private:
  DdsDataPlane& plane_;
  std::string topic_;
  const dds::TypeBinding& binding_;
  fdds::TypeSupport support_;
  ReaderEvents events_;
  std::optional<double> downsample_;
  std::optional<double> last_;
  std::atomic<std::size_t> matched_{0};
  void* data_;
};

class DdsDataPlane final : public DataPlane, public fdds::DataReaderListener {
 public:
  ~DdsDataPlane() override;
  std::string describe() const override;
  void leave_now() override {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  static Result<std::unique_ptr<DataPlane>> make(const DataPlaneOptions& options, const InformationTypeRegistry& types);

  Result<std::unique_ptr<SampleWriter>> create_writer(const std::string& topic, const std::string& type_name,
                                                      const ConnectionQos& qos) override;
  Result<std::unique_ptr<SampleReader>> create_reader(const std::string& topic, const std::string& type_name,
                                                      const ConnectionQos& qos, ReaderEvents events) override;
  Status announce(const RobotPresence& robot) override;
  void on_presence(std::function<void(PresenceChange, const RobotPresence&)> callback) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      presence_callback_ = callback;
    }
    const std::vector<RobotPresence> known = book_->robots();
    // Robots discovered before the callback was set are reported as joining now.
    if (callback) {
      for (const auto& r : known) callback(PresenceChange::kJoined, r);
    }
  }
  Status send_query(const QueryRequestMessage& request) override;
  Status send_answer(const QueryAnswerMessage& answer) override;
  void on_query(std::function<void(const QueryRequestMessage&)> callback) override;
  void on_answer(std::function<void(const QueryAnswerMessage&)> callback) override;
  Status send_auction(const AuctionMessage& message) override;
  void on_auction(std::function<void(const AuctionMessage&)> callback) override;
  std::size_t auction_readers(AuctionTopic topic) const override { return auction_.matched_readers(topic); }
  std::size_t auction_writers(AuctionTopic topic) const override {
    return auction_.matched_writers(topic) + (auction_.has_writer(topic) ? 0 : 1);
  }
  bool flush_auction(AuctionTopic topic, double seconds) const override { return auction_.wait_acked(topic, seconds); }
  bool auction_matched(const std::string& robot_id) const override {
    const std::vector<dds::ParticipantKey> announcers = book_->participants_of(robot_id);
    // Under DDS Security a robot writes only its role's topics (security/roles.hpp).
    std::function<bool(const char*)> writes;
    if (security_.identity) writes = [&](const char* topic) { return security::may_publish(security::Role::kRobot, robot_id, topic); };
    return std::ranges::any_of(announcers, [&](const dds::ParticipantKey& p) { return auction_.matched_both_ways(p, writes); });
  }
  Status send_demand(const DemandMessage& message) override;
  void on_demand(std::function<void(const DemandMessage&)> callback) override;
  Result<TaskTopics*> tasks() override {
    // Not mutex_: creating endpoints waits on Fast DDS threads that may be in on_data_available,
    // which takes mutex_.
    std::lock_guard<std::mutex> lock(tasks_mutex_);
    if (!task_topics_) {
      COMUTAR_ASSIGN_OR_RETURN(task_topics_, dds::make_task_topics(participant_, publisher_, subscriber_, security_.access));
    }
    return task_topics_.get();
  }
  Result<RobotStateTopic*> robot_states() override {
    std::lock_guard<std::mutex> lock(tasks_mutex_);
    if (!state_topic_) {
      auto speaks_for = [book = book_.get()](const std::string& robot, const dds::ParticipantKey& p) {
        const std::vector<dds::ParticipantKey> holders = book->participants_of(robot);
        return std::ranges::find(holders, p) != holders.end();
      };
      COMUTAR_ASSIGN_OR_RETURN(state_topic_, dds::make_robot_state_topic(participant_, publisher_, subscriber_, speaks_for));
    }
    return state_topic_.get();
  }
  Result<ClockTopic*> clock() override {
    std::lock_guard<std::mutex> lock(tasks_mutex_);
    if (!clock_topic_) {
      COMUTAR_ASSIGN_OR_RETURN(clock_topic_, dds::make_clock_topic(participant_, publisher_, subscriber_));
    }
    return clock_topic_.get();
  }
  Status advertise_ros_node(const std::string& name, const std::string& ns) override {
    std::lock_guard<std::mutex> lock(tasks_mutex_);
    if (ros_node_) return Error(ErrorCode::kFailedPrecondition, "this participant is a ROS 2 node already");
    COMUTAR_ASSIGN_OR_RETURN(ros_node_, dds::make_ros_discovery(participant_, publisher_, subscriber_, name, ns));
    return {};
  }
  // The ROS 2 node's readers and writers changed: published again.
  void ros_graph_changed() {
    std::lock_guard<std::mutex> lock(tasks_mutex_);
    if (ros_node_) (void)ros_node_->refresh();
  }
  std::vector<RobotPresence> robots() const override { return book_->robots(); }
  std::vector<PresenceConflict> presence_conflicts() const override { return book_->conflicts(); }

  // Presence reader callbacks.
  void on_data_available(fdds::DataReader* reader) override;
  // A robot whose writer lapsed (silent past its lease: killed, paused, cut off) leaves; if the
  // same writer is alive again (a pause, a partition that healed before the participant's
  // lease), it comes back with the announcement it had: its sample was taken, and is not sent
  // again.
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    if (s.not_alive_count_change > 0) report(book_->lapsed(s.last_publication_handle));
    if (s.alive_count_change > 0) report(book_->revived(s.last_publication_handle));
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    if (s.current_count_change < 0) report(book_->left(s.last_publication_handle));
  }

  fdds::Topic* acquire_topic(const std::string& name, const std::string& type_name);
  void release_topic(fdds::Topic* topic);
  fdds::Publisher* publisher() { return publisher_; }
  fdds::Subscriber* subscriber() { return subscriber_; }
  fdds::DomainParticipant* participant() { return participant_; }

 private:
  DdsDataPlane() = default;
  Result<const RegisteredType*> register_type(const std::string& information_type);
  // Presence changes to the callback, then what the guard held for robots now present.
  void report(dds::PresenceBook::Changes changes);
  void deliver(const dds::MessageGuard::Message& m, const PeerId& from);
  void start_presence();

  DataPlaneOptions options_;
  std::string profiles_;  // the XML profiles file loaded, if any
  const InformationTypeRegistry* types_ = nullptr;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, RegisteredType> registered_;
  struct TopicEntry {
    fdds::Topic* topic;
    int users;
  };
  std::map<std::string, TopicEntry> topics_;
  std::atomic<std::uint64_t> filter_counter_{0};

  fdds::TypeSupport announcement_type_;
  fdds::Topic* robots_topic_ = nullptr;
  fdds::DataWriter* announcer_ = nullptr;
  // Asserts the announcement writer's liveliness every lease / 8 (MANUAL_BY_TOPIC; see announce()).
  std::thread asserter_;
  std::mutex asserter_mutex_;
  std::condition_variable asserter_wake_;
  bool asserter_stop_ = false;
  fdds::DataReader* presence_reader_ = nullptr;
  static inline dds::ShmCleaned shm_cleaned_;  // at this process's first plane
  dds::Security security_;
  std::unique_ptr<dds::MessageGuard> guard_;
  std::unique_ptr<dds::PresenceBook> book_;
  mutable std::mutex mutex_;  // the callbacks
  std::function<void(PresenceChange, const RobotPresence&)> presence_callback_;
  std::function<void(const AuctionMessage&)> auction_callback_;
  std::function<void(const DemandMessage&)> demand_callback_;
  const dds::MessageGuard::Deliver deliver_ = [this](const dds::MessageGuard::Message& m, const PeerId& from) { deliver(m, from); };
  dds::Channel<msg::QueryRequest, msg::QueryRequestPubSubType> queries_;
  dds::Channel<msg::QueryAnswer, msg::QueryAnswerPubSubType> answers_;
  dds::AuctionChannels auction_;
  dds::Channel<msg::DemandMessage, msg::DemandMessagePubSubType> demands_;
  std::mutex tasks_mutex_;
  std::unique_ptr<TaskTopics> task_topics_;  // created on first use (guarded by tasks_mutex_)
  std::unique_ptr<ClockTopic> clock_topic_;  // likewise
  std::unique_ptr<RobotStateTopic> state_topic_;  // likewise
  std::unique_ptr<dds::RosDiscovery> ros_node_;  // advertise_ros_node's (guarded by tasks_mutex_)
};

DdsWriter::~DdsWriter() {
  if (writer != nullptr) {
    fdds::Topic* t = writer->get_topic();
    plane_.publisher()->delete_datawriter(writer);
    plane_.release_topic(t);
  }
  support_->deleteData(data_);
}

Status DdsWriter::write(const Sample& sample) {
  std::lock_guard<std::mutex> lock(mutex_);
  COMUTAR_RETURN_IF_ERROR(binding_.to_dds(sample, data_));
  if (const std::uint32_t size = support_->getSerializedSizeProvider(data_)(); size > support_->m_typeSize) {
    return Error(ErrorCode::kInvalidArgument, dds::past_wire_limit(topic_, support_.get_type_name(), size - 4));
  }
  if (!writer->write(data_)) return Error(ErrorCode::kInternal, topic_ + ": DataWriter::write failed");
  return {};
}

DdsReader::~DdsReader() {
  if (reader != nullptr) {
    reader->set_listener(nullptr);
    plane_.subscriber()->delete_datareader(reader);
  }
  if (filtered != nullptr) plane_.participant()->delete_contentfilteredtopic(filtered);
  plane_.release_topic(topic_handle);
  support_->deleteData(data_);
}


std::string DdsDataPlane::describe() const {
  const fdds::DomainParticipantQos& q = participant_->get_qos();
  const auto& d = q.wire_protocol().builtin.discovery_config;
  auto seconds = [](const Duration_t& t) { return format_number(t.seconds + t.nanosec * 1e-9); };
  return "participant '" + std::string(q.name().c_str()) + "' on domain " + std::to_string(options_.domain_id) +
         ", transport " + transport_name(options_.transport) + ", lease " + seconds(d.leaseDuration) + " s (announced every " + seconds(d.leaseDuration_announcementperiod) +
         " s)" + (profiles_.empty() ? "" : ", profiles from " + profiles_) + security_.describe() +
         (shm_cleaned_.segments == 0
              ? ""
              : "; removed " + std::to_string(shm_cleaned_.segments) + " shared-memory segment(s) of ended processes (" +
                    format_fixed(static_cast<double>(shm_cleaned_.bytes) / 1e6, 1) + " MB)");
}

Result<std::unique_ptr<DataPlane>> DdsDataPlane::make(const DataPlaneOptions& options, const InformationTypeRegistry& types) {
  if (options.domain_id < 0 || options.domain_id > 232) {
    return Error(ErrorCode::kInvalidArgument, "DDS domain id " + std::to_string(options.domain_id) + " outside [0, 232]");
  }
  // What killed processes left in /dev/shm goes before this process adds its own (once).
  static const dds::ShmCleaned cleaned = dds::clean_stale_shm();
  shm_cleaned_ = cleaned;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  COMUTAR_ASSIGN_OR_RETURN(const std::string profiles, dds::load_profiles(options));
  std::unique_ptr<DdsDataPlane> plane(new DdsDataPlane());
  plane->options_ = options;
  plane->types_ = &types;
  plane->profiles_ = profiles;

  fdds::DomainParticipantQos pqos = factory->get_default_participant_qos();
  dds::own_defaults(options, pqos);
  dds::apply_transport(options.transport, pqos);
  COMUTAR_ASSIGN_OR_RETURN(plane->security_, dds::secure(options, pqos));
  if (dds::choose_participant_id(options.domain_id, pqos) >= 0) {
    plane->participant_ = factory->create_participant(options.domain_id, pqos, plane->security_.listener.get(), fdds::StatusMask::none());
    pqos.wire_protocol().participant_id = -1;  // refused (taken in this process): Fast DDS's own choice
  }
  if (plane->participant_ == nullptr) {
    plane->participant_ = factory->create_participant(options.domain_id, pqos, plane->security_.listener.get(), fdds::StatusMask::none());
  }
  if (plane->participant_ == nullptr) {
    return Error(ErrorCode::kInternal, "cannot create a DDS participant on domain " + std::to_string(options.domain_id) +
                                           (plane->security_.identity ? " with DDS Security (" + options.security + "): Fast DDS logged why above" : ""));
  }
  plane->publisher_ = plane->participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  plane->subscriber_ = plane->participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (plane->publisher_ == nullptr || plane->subscriber_ == nullptr) {
    return Error(ErrorCode::kInternal, "cannot create a DDS publisher or subscriber");
  }
  plane->guard_ = std::make_unique<dds::MessageGuard>(options.participant_name);
  if (plane->security_.certifier) plane->guard_->bind_names(plane->security_.certifier);
  plane->book_ = std::make_unique<dds::PresenceBook>(*plane->guard_);
  plane->start_presence();
  // Every writer filters for the readers that ask it to (writer-side filtering needs the filter
  // class in the writer's participant too).
  if (plane->participant_->register_content_filter_factory(dds::kRecipientFilterClass, &dds::recipient_filters()) !=
      ReturnCode::RETCODE_OK) {
    return Error(ErrorCode::kInternal, "cannot register the auction topics' recipient filter");
  }
  if (plane->presence_reader_ == nullptr) return Error(ErrorCode::kInternal, "cannot create the presence reader");
  const dds::WriteAccess& access = plane->security_.access;
  constexpr auto kMessages = dds::ChannelKind::kMessages;
  if (!plane->queries_.start(plane->participant_, plane->publisher_, plane->subscriber_, kQueriesTopic, 100, {}, kMessages,
                             access.now(kQueriesTopic)) ||
      !plane->answers_.start(plane->participant_, plane->publisher_, plane->subscriber_, kQueryAnswersTopic, 100, {},
                             kMessages, access.now(kQueryAnswersTopic)) ||
      !plane->auction_.start(plane->participant_, plane->publisher_, plane->subscriber_, options.auction_recipient, access) ||
      !plane->demands_.start(plane->participant_, plane->publisher_, plane->subscriber_, kDemandsTopic, 1000, {},
                             kMessages, access.now(kDemandsTopic))) {
    return Error(ErrorCode::kInternal, "cannot create the query, auction and demand topics");
  }
  return std::unique_ptr<DataPlane>(std::move(plane));
}

DdsDataPlane::~DdsDataPlane() {
  if (asserter_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(asserter_mutex_);
      asserter_stop_ = true;
    }
    asserter_wake_.notify_all();
    asserter_.join();
  }
  if (participant_ == nullptr) return;
  if (presence_reader_ != nullptr) presence_reader_->set_listener(nullptr);
  queries_.stop();
  auction_.stop();
  demands_.stop();
  answers_.stop();
  std::unique_ptr<TaskTopics> tasks;
  std::unique_ptr<ClockTopic> clock;
  std::unique_ptr<RobotStateTopic> states;
  std::unique_ptr<dds::RosDiscovery> node;
  {
    std::lock_guard<std::mutex> lock(tasks_mutex_);
    tasks = std::move(task_topics_);
    clock = std::move(clock_topic_);
    states = std::move(state_topic_);
    node = std::move(ros_node_);
  }
  // Each deletes its endpoints, waiting for a callback in flight (which may need tasks_mutex_).
  tasks.reset();
  clock.reset();
  states.reset();
  node.reset();
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Result<const RegisteredType*> DdsDataPlane::register_type(const std::string& information_type) {
  auto it = registered_.find(information_type);
  if (it != registered_.end()) return &it->second;
  const dds::TypeBinding* binding = dds::find_binding(information_type);
  if (!types_->contains(information_type) && (binding == nullptr || !binding->device_topic)) {
    return Error(ErrorCode::kNotFound, "unknown information type '" + information_type + "'");
  }
  if (binding == nullptr) {
    return Error(ErrorCode::kNotFound, "information type '" + information_type + "' has no DDS binding");
  }
  fdds::TypeSupport support(dds::bounded(binding->make_type()));
  if (support.register_type(participant_) != ReturnCode::RETCODE_OK) {
    return Error(ErrorCode::kInternal, "cannot register DDS type for " + information_type);
  }
  return &registered_.emplace(information_type, RegisteredType{support, binding}).first->second;
}

fdds::Topic* DdsDataPlane::acquire_topic(const std::string& name, const std::string& type_name) {
  auto it = topics_.find(name);
  if (it != topics_.end()) {
    ++it->second.users;
    return it->second.topic;
  }
  fdds::Topic* t = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (t != nullptr) topics_[name] = {t, 1};
  return t;
}

void DdsDataPlane::release_topic(fdds::Topic* topic) {
  if (topic == nullptr) return;
  auto it = topics_.find(topic->get_name());
  if (it == topics_.end() || --it->second.users > 0) return;
  participant_->delete_topic(it->second.topic);
  topics_.erase(it);
}

Result<std::unique_ptr<SampleWriter>> DdsDataPlane::create_writer(const std::string& topic, const std::string& type_name,
                                                                  const ConnectionQos& qos) {
  COMUTAR_ASSIGN_OR_RETURN(auto type, register_type(type_name));
  fdds::Topic* t = acquire_topic(topic, type->support.get_type_name());
  if (t == nullptr) return Error(ErrorCode::kInvalidArgument, "cannot create topic '" + topic + "' for " + type_name);
  auto w = std::make_unique<DdsWriter>(*this, topic, *type->binding, type->support);
  if (qos.profile) {
    w->writer = publisher_->create_datawriter_with_profile(t, *qos.profile, w.get(), fdds::StatusMask::all());
  } else {
    const fdds::DataWriterQos wq = dds::writer_qos(publisher_->get_default_datawriter_qos(), qos, options_.liveliness_lease);
    w->writer = publisher_->create_datawriter(t, wq, w.get(), fdds::StatusMask::all());
  }
  if (w->writer == nullptr) {
    release_topic(t);
    return Error(ErrorCode::kInvalidArgument,
                 security_.access.why(topic, "cannot create a writer on '" + topic + "'" +
                                                 (qos.profile ? " with profile '" + *qos.profile + "'" : std::string())));
  }
  ros_graph_changed();
  return std::unique_ptr<SampleWriter>(std::move(w));
}

Result<std::unique_ptr<SampleReader>> DdsDataPlane::create_reader(const std::string& topic, const std::string& type_name,
                                                                  const ConnectionQos& qos, ReaderEvents events) {
  COMUTAR_ASSIGN_OR_RETURN(auto type, register_type(type_name));
  fdds::Topic* t = acquire_topic(topic, type->support.get_type_name());
  if (t == nullptr) return Error(ErrorCode::kInvalidArgument, "cannot create topic '" + topic + "' for " + type_name);
  auto r = std::make_unique<DdsReader>(*this, topic, *type->binding, type->support, std::move(events),
                                       qos.downsample_period);
  r->topic_handle = t;  // from here on the reader's destructor releases it
  fdds::TopicDescription* desc = t;
  if (!qos.filter_expression.empty()) {
    const std::string name = topic + "/filtered_" + std::to_string(++filter_counter_);
    r->filtered = participant_->create_contentfilteredtopic(name, t, qos.filter_expression, qos.filter_parameters);
    if (r->filtered == nullptr) {
      return Error(ErrorCode::kInvalidArgument, "content filter \"" + qos.filter_expression + "\" is not valid for " + type_name);
    }
    desc = r->filtered;
  }
  if (qos.profile) {
    r->reader = subscriber_->create_datareader_with_profile(desc, *qos.profile, r.get(), fdds::StatusMask::all());
  } else {
    const fdds::DataReaderQos rq = dds::reader_qos(subscriber_->get_default_datareader_qos(), qos, options_.liveliness_lease);
    r->reader = subscriber_->create_datareader(desc, rq, r.get(), fdds::StatusMask::all());
  }
  if (r->reader == nullptr) {
    return Error(ErrorCode::kInvalidArgument, "cannot create a reader on '" + topic + "'" +
                                                  (qos.profile ? " with profile '" + *qos.profile + "'" : std::string()));
  }
  ros_graph_changed();
  return std::unique_ptr<SampleReader>(std::move(r));
}

void DdsDataPlane::start_presence() {
  announcement_type_ = fdds::TypeSupport(dds::wire_type<msg::RobotAnnouncementPubSubType>());
  announcement_type_.register_type(participant_);
  robots_topic_ = participant_->create_topic(kRobotsTopic, announcement_type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (robots_topic_ == nullptr) return;
  fdds::DataReaderQos rq = subscriber_->get_default_datareader_qos();
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 1;
  // Any writer's lease is accepted (a robot started with a longer one is still seen); its loss
  // is detected on the lease that writer offers.
  rq.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  rq.liveliness().lease_duration = duration(options_.liveliness_lease);
  dds::bounded_history(rq, 1);
  presence_reader_ = subscriber_->create_datareader(robots_topic_, rq, this, fdds::StatusMask::all());
}

Status DdsDataPlane::announce(const RobotPresence& robot) {
  if (announcer_ == nullptr) {
    fdds::DataWriterQos wq = publisher_->get_default_datawriter_qos();
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 1;
    // Presence is this writer's liveliness. AUTOMATIC liveliness travels on the participant's
    // liveliness writer, reliable and in order with Fast DDS's fixed 3 s heartbeat: one lost
    // assertion under packet loss outlived the 2 s lease (a live robot left and came back 8 times
    // a minute at 30 % loss). MANUAL_BY_TOPIC assertions are heartbeats of this writer itself,
    // each one standing alone: sent every lease / 8, a lapse takes 8 losses in a row. Readers
    // asking for AUTOMATIC accept it, so older robots still see this one.
    wq.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    wq.liveliness().lease_duration = duration(options_.liveliness_lease);
    dds::bounded_history(wq, 1);
    dds::repaired_quickly(wq);
    announcer_ = publisher_->create_datawriter(robots_topic_, wq);
    if (announcer_ == nullptr) return Error(ErrorCode::kInternal, security_.access.why(kRobotsTopic, "cannot create the announcement writer"));
    asserter_ = std::thread([this, period = std::chrono::duration<double>(options_.liveliness_lease / 8)] {
      std::unique_lock<std::mutex> lock(asserter_mutex_);
      while (!asserter_wake_.wait_for(lock, period, [this] { return asserter_stop_; })) {
        (void)announcer_->assert_liveliness();
      }
    });
  }
  msg::RobotAnnouncement a = to_wire(robot);
  if (!announcer_->write(&a)) return Error(ErrorCode::kInternal, "cannot publish the robot announcement");
  return {};
}

void DdsDataPlane::on_data_available(fdds::DataReader* reader) {
  msg::RobotAnnouncement a;
  fdds::SampleInfo info;
  while (reader->take_next_sample(&a, &info) == ReturnCode::RETCODE_OK) {
    if (!info.valid_data) continue;
    report(book_->heard(info.publication_handle, from_wire(a)));
  }
}

Status DdsDataPlane::send_query(const QueryRequestMessage& r) {
  msg::QueryRequest m = to_wire(r);
  if (!queries_.write(m)) return Error(ErrorCode::kInternal, security_.access.why(kQueriesTopic, "cannot publish query " + r.query_id));
  return {};
}

Status DdsDataPlane::send_answer(const QueryAnswerMessage& a) {
  msg::QueryAnswer m = to_wire(a);
  if (!answers_.write(m)) {
    return Error(ErrorCode::kInternal, security_.access.why(kQueryAnswersTopic, "cannot publish the answer to " + a.query_id));
  }
  return {};
}

void DdsDataPlane::on_query(std::function<void(const QueryRequestMessage&)> callback) {
  queries_.on_message([cb = std::move(callback)](const msg::QueryRequest& m) {
    if (cb) cb(from_wire(m));
  });
}

void DdsDataPlane::on_answer(std::function<void(const QueryAnswerMessage&)> callback) {
  answers_.on_message([cb = std::move(callback)](const msg::QueryAnswer& m) {
    if (cb) cb(from_wire(m));
  });
}

Status DdsDataPlane::send_auction(const AuctionMessage& m) {
  if (!auction_.write(m)) {
    const std::string topic = topic_name(topic_of(m));
    return Error(ErrorCode::kInternal, security_.access.why(topic, "cannot publish on " + topic));
  }
  return {};
}

void DdsDataPlane::on_auction(std::function<void(const AuctionMessage&)> callback) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auction_callback_ = std::move(callback);
  }
  auction_.on_message_from([this](const AuctionMessage& m, const dds::ParticipantKey& from) {
    guard_->admit(m, dds::peer_id(from), deliver_);
  });
}

Status DdsDataPlane::send_demand(const DemandMessage& d) {
  COMUTAR_ASSIGN_OR_RETURN(auto m, to_wire(d));
  if (!demands_.write(m)) {
    return Error(ErrorCode::kInternal, security_.access.why(kDemandsTopic, std::string("cannot publish the demand message ") + to_string(d.kind)));
  }
  return {};
}

void DdsDataPlane::on_demand(std::function<void(const DemandMessage&)> callback) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    demand_callback_ = std::move(callback);
  }
  demands_.on_message_from([this](const msg::DemandMessage& m, const dds::ParticipantKey& from) {
    if (auto d = from_wire(m)) {
      guard_->admit(*d, dds::peer_id(from), deliver_);
    }
  });
}

void DdsDataPlane::deliver(const dds::MessageGuard::Message& m, const PeerId& from) {
  std::function<void(const AuctionMessage&)> on_auction;
  std::function<void(const DemandMessage&)> on_demand;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    on_auction = auction_callback_;
    on_demand = demand_callback_;
  }
  if (const auto* a = std::get_if<AuctionMessage>(&m)) {
    auction_.heard(sender_of(*a), from);  // where replies to it go (AuctionChannels::write)
    if (on_auction) on_auction(*a);
  }
  if (const auto* d = std::get_if<DemandMessage>(&m); d != nullptr && on_demand) on_demand(*d);
}

void DdsDataPlane::report(dds::PresenceBook::Changes changes) {
  std::function<void(PresenceChange, const RobotPresence&)> cb;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cb = presence_callback_;
  }
  if (cb) {
    for (const auto& [change, robot] : changes.events) cb(change, robot);
  }
  for (auto& [m, peer] : changes.ready) guard_->admit(std::move(m), peer, deliver_);
}

}  // namespace

Result<std::unique_ptr<DataPlane>> DataPlane::create(const DataPlaneOptions& options, const InformationTypeRegistry& types) {
  return DdsDataPlane::make(options, types);
}

}  // namespace comutar
