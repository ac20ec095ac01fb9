// The Fast DDS implementation of the data plane (internal to dds/). One DomainParticipant per
// DdsDataPlane, one Publisher and Subscriber, topics shared by the endpoints that use them. The
// participant may host more robots than its own (host(): `comutar fleet`); each hosted robot is
// a HostedPlane with its own presence writer and callbacks (Listeners), sharing the rest.
//
// Threads: the callbacks run on Fast DDS's threads (and, for what this participant writes, on
// the writing thread). `mutex_` guards the listeners; it is never held while a callback runs.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "comutar/msg/FrameworkPubSubTypes.h"
#include "dataplane/data_plane.hpp"
#include "dds/auction_channels.hpp"
#include "dds/channel.hpp"
#include "dds/message_guard.hpp"
#include "dds/presence_book.hpp"
#include "dds/ros_discovery.hpp"
#include "dds/secure_participant.hpp"
#include "dds/shm_cleaner.hpp"
#include "dds/type_bindings.hpp"

namespace comutar::dds {

// A type registered with the participant, shared by the topics that carry it.
struct RegisteredType {
  fdds::TypeSupport support;
  const TypeBinding* binding = nullptr;  // null for framework messages
};

// One robot's callbacks on the participant: the plane's own or a hosted robot's.
struct Listeners {
  std::string robot;  // an auction message addressed to another robot skips it; empty: it takes all
  std::function<void(PresenceChange, const RobotPresence&)> presence;
  std::function<void(const QueryRequestMessage&)> query;
  std::function<void(const QueryAnswerMessage&)> answer;
  std::function<void(const AuctionMessage&)> auction;
  std::function<void(const DemandMessage&)> demand;
  // The threads calling one of these now (an entry per call in flight, under the plane's mutex_),
  // so that a setter waits out the old callback whichever thread delivers: a channel's, the
  // presence reader's (what a robot sent before its presence was heard), the writer's own.
  std::vector<std::thread::id> running;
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
  Status announce(const RobotPresence& robot) override { return announce_on(announcer_, robot); }
  void on_presence(std::function<void(PresenceChange, const RobotPresence&)> callback) override {
    set_presence(*own_, std::move(callback));
  }
  Status send_query(const QueryRequestMessage& request) override;
  Status send_answer(const QueryAnswerMessage& answer) override;
  void on_query(std::function<void(const QueryRequestMessage&)> callback) override { set_query(*own_, std::move(callback)); }
  void on_answer(std::function<void(const QueryAnswerMessage&)> callback) override { set_answer(*own_, std::move(callback)); }
  Status send_auction(const AuctionMessage& message) override;
  void on_auction(std::function<void(const AuctionMessage&)> callback) override { set_auction(*own_, std::move(callback)); }
  std::size_t auction_readers(AuctionTopic topic) const override { return auction_.matched_readers(topic); }
  std::size_t auction_writers(AuctionTopic topic) const override {
    return auction_.matched_writers(topic) + (auction_.has_writer(topic) ? 0 : 1);
  }
  bool flush_auction(AuctionTopic topic, double seconds) const override { return auction_.wait_acked(topic, seconds); }
  bool auction_matched(const std::string& robot_id) const override;
  std::size_t participants_of(const std::set<std::string>& robots) const override;
  Status send_demand(const DemandMessage& message) override;
  void on_demand(std::function<void(const DemandMessage&)> callback) override { set_demand(*own_, std::move(callback)); }
  Result<TaskTopics*> tasks() override;
  Result<RobotStateTopic*> robot_states() override;
  Result<ClockTopic*> clock() override;
  Status advertise_ros_node(const std::string& name, const std::string& ns) override;
  std::vector<RobotPresence> robots() const override { return book_->robots(); }
  std::vector<PresenceConflict> presence_conflicts() const override { return book_->conflicts(); }
  Result<std::unique_ptr<DataPlane>> host(const std::string& robot_id) override;  // hosted_plane.cpp

  // What a hosted robot's plane shares (hosted_plane.cpp). Each setter returns once the old
  // callback is not running (unless called from inside it).
  void set_presence(Listeners& l, std::function<void(PresenceChange, const RobotPresence&)> cb);
  void set_query(Listeners& l, std::function<void(const QueryRequestMessage&)> cb);
  void set_answer(Listeners& l, std::function<void(const QueryAnswerMessage&)> cb);
  void set_auction(Listeners& l, std::function<void(const AuctionMessage&)> cb);
  void set_demand(Listeners& l, std::function<void(const DemandMessage&)> cb);
  // Its callbacks are not running once this returns.
  void detach(const std::shared_ptr<Listeners>& l);
  // Hosting (DataPlaneOptions::hosting): the addressed topics filtered for the robots hosted now.
  void refilter();
  // Publishes `robot` on `writer`, created (and asserted alive every lease / 8) on first use.
  Status announce_on(fdds::DataWriter*& writer, const RobotPresence& robot);
  // A hosted robot's presence goes: peers see it leave at once.
  void retire_announcer(fdds::DataWriter*& writer);
  // A hosted robot's readers and writers: its ROS 2 node's (advertise_hosted_node).
  Result<std::unique_ptr<SampleWriter>> create_writer_of(const std::string& robot, const std::string& topic,
                                                         const std::string& type_name, const ConnectionQos& qos);
  Result<std::unique_ptr<SampleReader>> create_reader_of(const std::string& robot, const std::string& topic,
                                                         const std::string& type_name, const ConnectionQos& qos, ReaderEvents events);
  // A hosted robot as a ROS 2 node of its own on this participant's ros_discovery_info, beside
  // the participant's (its advertise_ros_node's, else its participant name in "/"); forgotten
  // when the robot goes.
  Status advertise_hosted_node(const std::string& robot, const std::string& name, const std::string& ns);
  void forget_hosted_node(const std::string& robot);
  // A new reader or writer, the hosted robot's (empty: the participant's): the ROS 2 graph is
  // published again.
  void claim_for_ros(const std::string& robot, const eprosima::fastrtps::rtps::GUID_t& guid);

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
  // Presence changes to the callbacks, then what the guard held for robots now present.
  void report(PresenceBook::Changes changes);
  void deliver(const MessageGuard::Message& m, const PeerId& from);
  void start_presence();
  // One listener's callback, copied, its listener marked running until it has been called (or
  // the copy is dropped).
  template <class F>
  class Call {
   public:
    Call(DdsDataPlane& plane, std::shared_ptr<Listeners> listener, F f)
        : plane_(&plane), listener_(std::move(listener)), f_(std::move(f)) {}
    Call(Call&& other) noexcept : plane_(other.plane_), listener_(std::move(other.listener_)), f_(std::move(other.f_)) {}
    Call(const Call&) = delete;
    Call& operator=(const Call&) = delete;
    Call& operator=(Call&&) = delete;
    ~Call() { done(); }
    template <class... A>
    void operator()(const A&... args) {
      f_(args...);
      done();
    }
    // Several calls in one run: `g(f)`.
    template <class G>
    void with(const G& g) {
      g(f_);
      done();
    }

   private:
    void done() {
      if (listener_) plane_->finished(*listener_);
      listener_.reset();
    }
    DdsDataPlane* plane_;
    std::shared_ptr<Listeners> listener_;
    F f_;
  };
  // Every listener's callback `field` (the listener of `to` only, when a listener names its
  // robot), each marked running on this thread until called.
  template <class F>
  std::vector<Call<F>> callbacks(F Listeners::*field, const std::string& to = {});
  void finished(Listeners& l);
  // Returns once no thread but this one runs a callback of `l` (at once when this thread runs
  // one: a callback that sets a listener finishes its own run).
  void wait_idle(Listeners& l);
  // Sets one of `l`'s callbacks, then installs the channel's again (`resync`).
  template <class F>
  void set_listener(Listeners& l, F Listeners::*field, F cb, void (DdsDataPlane::*resync)());
  // The channels' callbacks installed again: one running for a listener just changed has returned.
  void resync_queries();
  void resync_answers();
  void resync_auction();
  void resync_demands();

  DataPlaneOptions options_;
  std::string profiles_;  // the XML profiles file loaded, if any
  const InformationTypeRegistry* types_ = nullptr;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex endpoints_mutex_;  // registered_, topics_: endpoints are created and deleted from any thread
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
  // Asserts every announcement writer's liveliness every lease / 8 (MANUAL_BY_TOPIC; see announce_on()).
  std::thread asserter_;
  std::mutex asserter_mutex_;
  std::condition_variable asserter_wake_;
  bool asserter_stop_ = false;
  std::vector<fdds::DataWriter*> announcers_;  // guarded by asserter_mutex_
  fdds::DataReader* presence_reader_ = nullptr;
  static inline ShmCleaned shm_cleaned_;  // at this process's first plane
  Security security_;
  std::unique_ptr<MessageGuard> guard_;
  std::unique_ptr<PresenceBook> book_;
  mutable std::mutex mutex_;  // listeners_ and what they hold
  std::condition_variable idle_;  // a Listeners' running emptied
  std::mutex refilter_mutex_;  // one refilter() at a time: the newest set is applied last
  std::vector<std::shared_ptr<Listeners>> listeners_;  // the plane's own first
  std::shared_ptr<Listeners> own_;
  const MessageGuard::Deliver deliver_ = [this](const MessageGuard::Message& m, const PeerId& from) { deliver(m, from); };
  Channel<msg::QueryRequest, msg::QueryRequestPubSubType> queries_;
  Channel<msg::QueryAnswer, msg::QueryAnswerPubSubType> answers_;
  AuctionChannels auction_;
  Channel<msg::DemandMessage, msg::DemandMessagePubSubType> demands_;
  std::mutex tasks_mutex_;
  std::unique_ptr<TaskTopics> task_topics_;  // created on first use (guarded by tasks_mutex_)
  std::unique_ptr<ClockTopic> clock_topic_;  // likewise
  std::unique_ptr<RobotStateTopic> state_topic_;  // likewise
  std::unique_ptr<RosDiscovery> ros_node_;  // advertise_ros_node's (guarded by tasks_mutex_)
  HostedRosNodes ros_hosted_;               // the hosted robots' nodes (likewise)
};

}  // namespace comutar::dds
