#include "dds/clock_topic.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "dds/channel.hpp"
#include "dds/ros_time.hpp"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"

namespace comutar::dds {

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

rosgraph_msgs::msg::Clock to_wire(double t) {
  rosgraph_msgs::msg::Clock m;
  m.clock(to_ros_time(t));
  return m;
}

class DdsClockTopic final : public ClockTopic, public fdds::DataReaderListener {
 public:
  DdsClockTopic(fdds::DomainParticipant* p, fdds::Publisher* pub, fdds::Subscriber* sub)
      : participant_(p), publisher_(pub), subscriber_(sub) {}
  // Deleting the reader waits for a callback a DDS thread is running in this object (which may
  // be waiting for callback_mutex_, so that is not held here).
  ~DdsClockTopic() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      subscriber_->delete_datareader(reader_);
    }
    if (writer_ != nullptr) publisher_->delete_datawriter(writer_);
  }
  bool start() {
    type_ = fdds::TypeSupport(wire_type<rosgraph_msgs::msg::ClockPubSubType>());
    if (type_.register_type(participant_) != ReturnCode_t::RETCODE_OK) return false;
    topic_ = participant_->create_topic(kClockTopic, type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    return topic_ != nullptr;
  }
  Status publish(double t) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (writer_ == nullptr) {
      fdds::DataWriterQos q = publisher_->get_default_datawriter_qos();
      q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      q.history().depth = 1;
      bounded_history(q, 1);
      repaired_quickly(q);
      writer_ = publisher_->create_datawriter(topic_, q);
      if (writer_ == nullptr) return Error(ErrorCode::kInternal, std::string("cannot create a writer of ") + kClockTopic);
    }
    rosgraph_msgs::msg::Clock m = to_wire(t);
    if (!writer_->write(&m)) return Error(ErrorCode::kInternal, std::string("cannot publish on ") + kClockTopic);
    return {};
  }
  Status on_time(std::function<void(double)> callback) override {
    const bool unset = !callback;
    {
      std::lock_guard<std::mutex> lock(callback_mutex_);
      callback_ = std::move(callback);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (reader_ != nullptr || unset) return {};  // unsetting does not make a follower
    fdds::DataReaderQos q = subscriber_->get_default_datareader_qos();
    q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
    bounded_history(q, 1);
    fdds::StatusMask mask = fdds::StatusMask::data_available();
    mask << fdds::StatusMask::subscription_matched();
    reader_ = subscriber_->create_datareader(topic_, q, this, mask);
    if (reader_ == nullptr) return Error(ErrorCode::kInternal, std::string("cannot create a reader of ") + kClockTopic);
    return {};
  }
  std::size_t writers() const override { return writers_.load(); }

  void on_data_available(fdds::DataReader* r) override {
    rosgraph_msgs::msg::Clock m;
    fdds::SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(callback_mutex_);
      if (callback_) callback_(from_ros_time(m.clock()));
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    writers_ = static_cast<std::size_t>(std::max(0, s.current_count));
  }

 private:
  fdds::DomainParticipant* participant_;
  fdds::Publisher* publisher_;
  fdds::Subscriber* subscriber_;
  fdds::TypeSupport type_;
  fdds::Topic* topic_ = nullptr;
  std::mutex mutex_;  // the endpoints, created on first use
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  std::mutex callback_mutex_;
  std::function<void(double)> callback_;
  std::atomic<std::size_t> writers_{0};
};

}  // namespace

Result<std::unique_ptr<ClockTopic>> make_clock_topic(fdds::DomainParticipant* participant, fdds::Publisher* publisher,
                                                     fdds::Subscriber* subscriber) {
  auto clock = std::make_unique<DdsClockTopic>(participant, publisher, subscriber);
  if (!clock->start()) return Error(ErrorCode::kInternal, std::string("cannot create the topic ") + kClockTopic);
  return std::unique_ptr<ClockTopic>(std::move(clock));
}

}  // namespace comutar::dds
