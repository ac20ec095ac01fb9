#include "dds/robot_state_topic.hpp"

#include <cmath>
#include <mutex>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <spdlog/spdlog.h>

#include "dds/framework_codec.hpp"

namespace comutar::dds {

namespace {

using eprosima::fastrtps::types::ReturnCode_t;

template <class Qos>
void as_state_table(Qos& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;  // per robot
  bounded_history(q, 1, true);
}

class DdsRobotStateTopic final : public RobotStateTopic, public fdds::DataReaderListener {
 public:
  DdsRobotStateTopic(fdds::DomainParticipant* p, fdds::Publisher* pub, fdds::Subscriber* sub, SpeaksFor speaks_for)
      : participant_(p), publisher_(pub), subscriber_(sub), speaks_for_(std::move(speaks_for)) {}
  // Deleting the reader waits for a callback a DDS thread runs here (callback_mutex_ not held).
  ~DdsRobotStateTopic() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      subscriber_->delete_datareader(reader_);
    }
    if (writer_ != nullptr) publisher_->delete_datawriter(writer_);
  }
  bool start() {
    type_ = fdds::TypeSupport(wire_type<msg::RobotStatePubSubType>());
    if (type_.register_type(participant_) != ReturnCode_t::RETCODE_OK) return false;
    topic_ = participant_->create_topic(kRobotStatesTopic, type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    return topic_ != nullptr;
  }
  Status publish(const RobotStateMessage& state) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (writer_ == nullptr) {
      fdds::DataWriterQos q = publisher_->get_default_datawriter_qos();
      as_state_table(q);
      writer_ = publisher_->create_datawriter(topic_, q);
      if (writer_ == nullptr) return Error(ErrorCode::kInternal, std::string("cannot create a writer of ") + kRobotStatesTopic);
    }
    msg::RobotState m = comutar::to_wire(state);
    if (const std::uint32_t size = type_->getSerializedSizeProvider(&m)(); size > type_->m_typeSize) {
      return Error(ErrorCode::kInvalidArgument, past_wire_limit(kRobotStatesTopic, type_.get_type_name(), size - 4));
    }
    if (!writer_->write(&m)) return Error(ErrorCode::kInternal, std::string("cannot publish on ") + kRobotStatesTopic);
    return {};
  }
  Status on_state(std::function<void(const RobotStateMessage&)> callback) override {
    const bool unset = !callback;
    {
      std::lock_guard<std::mutex> lock(callback_mutex_);
      callback_ = std::move(callback);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (reader_ != nullptr || unset) return {};
    fdds::DataReaderQos q = subscriber_->get_default_datareader_qos();
    as_state_table(q);
    reader_ = subscriber_->create_datareader(topic_, q, this, fdds::StatusMask::data_available());
    if (reader_ == nullptr) return Error(ErrorCode::kInternal, std::string("cannot create a reader of ") + kRobotStatesTopic);
    return {};
  }
  void on_data_available(fdds::DataReader* r) override {
    msg::RobotState m;
    fdds::SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (!speaks_for_(m.robot_id(), participant_of(info.publication_handle))) {
        spdlog::debug("{}: a state of {} from a participant whose presence does not hold it, dropped",
                      kRobotStatesTopic, m.robot_id());
        continue;
      }
      std::lock_guard<std::mutex> lock(callback_mutex_);
      if (callback_) callback_(comutar::from_wire(m));
    }
  }

 private:
  fdds::DomainParticipant* participant_;
  fdds::Publisher* publisher_;
  fdds::Subscriber* subscriber_;
  SpeaksFor speaks_for_;
  fdds::TypeSupport type_;
  fdds::Topic* topic_ = nullptr;
  std::mutex mutex_;  // the endpoints, created on first use
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  std::mutex callback_mutex_;
  std::function<void(const RobotStateMessage&)> callback_;
};

}  // namespace

Result<std::unique_ptr<RobotStateTopic>> make_robot_state_topic(fdds::DomainParticipant* participant,
                                                                fdds::Publisher* publisher, fdds::Subscriber* subscriber,
                                                                SpeaksFor speaks_for) {
  auto topic = std::make_unique<DdsRobotStateTopic>(participant, publisher, subscriber, std::move(speaks_for));
  if (!topic->start()) return Error(ErrorCode::kInternal, std::string("cannot create the topic ") + kRobotStatesTopic);
  return std::unique_ptr<RobotStateTopic>(std::move(topic));
}

}  // namespace comutar::dds
