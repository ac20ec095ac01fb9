// The Fast DDS implementation of the data plane (dds/dds_data_plane.hpp): the participant, its
// presence, and the framework's message topics. Sample endpoints are in dds_endpoints.cpp; the
// listeners and hosted robots in hosted_plane.cpp.
#include "dds/dds_data_plane.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "dds/clock_topic.hpp"
#include "dds/framework_codec.hpp"
#include "dds/participant_qos.hpp"
#include "dds/recipient_filter.hpp"
#include "dds/robot_state_topic.hpp"
#include "dds/task_topics.hpp"
#include "model/format.hpp"
#include "security/roles.hpp"

namespace comutar {

std::string output_topic(const std::string& robot, const std::string& instance, const std::string& port) {
  return "rt/" + robot + "/" + instance + "/" + port;
}

namespace dds {

using eprosima::fastrtps::Duration_t;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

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
  if (options.hosting && !options.auction_recipient.empty()) {
    return Error(ErrorCode::kInvalidArgument, "a participant hosting robots takes what is for each of them, not only for '" +
                                                  options.auction_recipient + "' (hosting with an auction recipient)");
  }
  // What killed processes left in /dev/shm goes before this process adds its own (once).
  static const ShmCleaned cleaned = clean_stale_shm();
  shm_cleaned_ = cleaned;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  COMUTAR_ASSIGN_OR_RETURN(const std::string profiles, load_profiles(options));
  std::unique_ptr<DdsDataPlane> plane(new DdsDataPlane());
  plane->options_ = options;
  plane->types_ = &types;
  plane->profiles_ = profiles;

  fdds::DomainParticipantQos pqos = factory->get_default_participant_qos();
  own_defaults(options, pqos);
  apply_transport(options.transport, pqos);
  COMUTAR_ASSIGN_OR_RETURN(plane->security_, secure(options, pqos));
  if (choose_participant_id(options.domain_id, pqos) >= 0) {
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
  plane->guard_ = std::make_unique<MessageGuard>(options.participant_name);
  if (plane->security_.certifier) plane->guard_->bind_names(plane->security_.certifier);
  plane->book_ = std::make_unique<PresenceBook>(*plane->guard_);
  plane->own_ = std::make_shared<Listeners>();
  plane->listeners_.push_back(plane->own_);
  plane->start_presence();
  // Every writer filters for the readers that ask it to (writer-side filtering needs the filter
  // class in the writer's participant too).
  if (plane->participant_->register_content_filter_factory(kRecipientFilterClass, &recipient_filters()) !=
      ReturnCode::RETCODE_OK) {
    return Error(ErrorCode::kInternal, "cannot register the auction topics' recipient filter");
  }
  if (plane->presence_reader_ == nullptr) return Error(ErrorCode::kInternal, "cannot create the presence reader");
  const WriteAccess& access = plane->security_.access;
  constexpr auto kMessages = ChannelKind::kMessages;
  if (!plane->queries_.start(plane->participant_, plane->publisher_, plane->subscriber_, kQueriesTopic, 100, {}, kMessages,
                             access.now(kQueriesTopic)) ||
      !plane->answers_.start(plane->participant_, plane->publisher_, plane->subscriber_, kQueryAnswersTopic, 100, {},
                             kMessages, access.now(kQueryAnswersTopic)) ||
      !plane->auction_.start(plane->participant_, plane->publisher_, plane->subscriber_,
                             RecipientSelection{options.auction_recipient, options.hosting}, access) ||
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
  std::unique_ptr<RosDiscovery> node;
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

void DdsDataPlane::start_presence() {
  announcement_type_ = fdds::TypeSupport(wire_type<msg::RobotAnnouncementPubSubType>());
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
  bounded_history(rq, 1);
  presence_reader_ = subscriber_->create_datareader(robots_topic_, rq, this, fdds::StatusMask::all());
}

Status DdsDataPlane::announce_on(fdds::DataWriter*& writer, const RobotPresence& robot) {
  if (writer == nullptr) {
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
    // asking for AUTOMATIC accept it, so older robots still see this one. One writer per robot
    // (a hosted robot has its own): a robot that goes is its writer's unmatching.
    wq.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    wq.liveliness().lease_duration = duration(options_.liveliness_lease);
    bounded_history(wq, 1);
    repaired_quickly(wq);
    writer = publisher_->create_datawriter(robots_topic_, wq);
    if (writer == nullptr) return Error(ErrorCode::kInternal, security_.access.why(kRobotsTopic, "cannot create the announcement writer"));
    std::lock_guard<std::mutex> lock(asserter_mutex_);
    announcers_.push_back(writer);
    if (!asserter_.joinable()) {
      asserter_ = std::thread([this, period = std::chrono::duration<double>(options_.liveliness_lease / 8)] {
        std::unique_lock<std::mutex> held(asserter_mutex_);
        while (!asserter_wake_.wait_for(held, period, [this] { return asserter_stop_; })) {
          for (fdds::DataWriter* w : announcers_) (void)w->assert_liveliness();
        }
      });
    }
  }
  msg::RobotAnnouncement a = to_wire(robot);
  if (!writer->write(&a)) return Error(ErrorCode::kInternal, "cannot publish the robot announcement");
  return {};
}

void DdsDataPlane::retire_announcer(fdds::DataWriter*& writer) {
  if (writer == nullptr) return;
  {
    std::lock_guard<std::mutex> lock(asserter_mutex_);
    std::erase(announcers_, writer);
  }
  publisher_->delete_datawriter(writer);
  writer = nullptr;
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

Status DdsDataPlane::send_auction(const AuctionMessage& m) {
  if (!auction_.write(m)) {
    const std::string topic = topic_name(topic_of(m));
    return Error(ErrorCode::kInternal, security_.access.why(topic, "cannot publish on " + topic));
  }
  return {};
}

Status DdsDataPlane::send_demand(const DemandMessage& d) {
  COMUTAR_ASSIGN_OR_RETURN(auto m, to_wire(d));
  if (!demands_.write(m)) {
    return Error(ErrorCode::kInternal, security_.access.why(kDemandsTopic, std::string("cannot publish the demand message ") + to_string(d.kind)));
  }
  return {};
}


bool DdsDataPlane::auction_matched(const std::string& robot_id) const {
  const std::vector<ParticipantKey> announcers = book_->participants_of(robot_id);
  // Under DDS Security a robot writes only its role's topics (security/roles.hpp).
  std::function<bool(const char*)> writes;
  if (security_.identity) writes = [&](const char* topic) { return security::may_publish(security::Role::kRobot, robot_id, topic); };
  return std::ranges::any_of(announcers, [&](const ParticipantKey& p) { return auction_.matched_both_ways(p, writes); });
}

std::size_t DdsDataPlane::participants_of(const std::set<std::string>& robots) const {
  std::set<ParticipantKey> out;
  for (const std::string& r : robots) {
    for (const ParticipantKey& p : book_->participants_of(r)) out.insert(p);
  }
  return out.size();
}

// Not mutex_: creating endpoints waits on Fast DDS threads that may be in on_data_available,
// which takes mutex_.
Result<TaskTopics*> DdsDataPlane::tasks() {
  std::lock_guard<std::mutex> lock(tasks_mutex_);
  if (!task_topics_) {
    COMUTAR_ASSIGN_OR_RETURN(task_topics_, make_task_topics(participant_, publisher_, subscriber_, security_.access));
  }
  return task_topics_.get();
}

Result<RobotStateTopic*> DdsDataPlane::robot_states() {
  std::lock_guard<std::mutex> lock(tasks_mutex_);
  if (!state_topic_) {
    auto speaks_for = [book = book_.get()](const std::string& robot, const ParticipantKey& p) {
      const std::vector<ParticipantKey> holders = book->participants_of(robot);
      return std::ranges::find(holders, p) != holders.end();
    };
    COMUTAR_ASSIGN_OR_RETURN(state_topic_, make_robot_state_topic(participant_, publisher_, subscriber_, speaks_for));
  }
  return state_topic_.get();
}

Result<ClockTopic*> DdsDataPlane::clock() {
  std::lock_guard<std::mutex> lock(tasks_mutex_);
  if (!clock_topic_) {
    COMUTAR_ASSIGN_OR_RETURN(clock_topic_, make_clock_topic(participant_, publisher_, subscriber_));
  }
  return clock_topic_.get();
}

Status DdsDataPlane::advertise_ros_node(const std::string& name, const std::string& ns) {
  std::lock_guard<std::mutex> lock(tasks_mutex_);
  if (ros_node_) return Error(ErrorCode::kFailedPrecondition, "this participant is a ROS 2 node already");
  COMUTAR_ASSIGN_OR_RETURN(ros_node_, make_ros_discovery(participant_, publisher_, subscriber_, name, ns, ros_hosted_));
  return {};
}

Status DdsDataPlane::advertise_hosted_node(const std::string& robot, const std::string& name, const std::string& ns) {
  std::lock_guard<std::mutex> lock(tasks_mutex_);
  ros_hosted_.nodes[robot] = {name, ns};
  if (!ros_node_) {
    COMUTAR_ASSIGN_OR_RETURN(ros_node_, make_ros_discovery(participant_, publisher_, subscriber_, options_.participant_name, "/", ros_hosted_));
    return {};
  }
  return ros_node_->refresh(ros_hosted_);
}

void DdsDataPlane::forget_hosted_node(const std::string& robot) {
  std::lock_guard<std::mutex> lock(tasks_mutex_);
  ros_hosted_.nodes.erase(robot);
  std::erase_if(ros_hosted_.owner, [&](const auto& entry) { return entry.second == robot; });
  if (ros_node_) (void)ros_node_->refresh(ros_hosted_);
}

void DdsDataPlane::claim_for_ros(const std::string& robot, const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::lock_guard<std::mutex> lock(tasks_mutex_);
  if (!robot.empty()) ros_hosted_.owner[guid] = robot;
  if (ros_node_) (void)ros_node_->refresh(ros_hosted_);
}

}  // namespace dds

Result<std::unique_ptr<DataPlane>> DataPlane::create(const DataPlaneOptions& options, const InformationTypeRegistry& types) {
  return dds::DdsDataPlane::make(options, types);
}

}  // namespace comutar
