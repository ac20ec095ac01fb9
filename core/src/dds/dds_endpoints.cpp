// The data plane's sample endpoints: a writer and a reader per sensor-database connection or
// device topic, on the types their bindings give (dds/type_bindings.hpp).
#include <algorithm>
#include <atomic>
#include <mutex>
#include <optional>

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>

#include "dds/dds_data_plane.hpp"
#include "dds/endpoint_qos.hpp"
#include "dds/wire_limits.hpp"

namespace comutar::dds {

namespace {

using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

class DdsWriter final : public SampleWriter, public fdds::DataWriterListener {
 public:
  DdsWriter(DdsDataPlane& plane, std::string topic, const TypeBinding& binding, fdds::TypeSupport support)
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
  const TypeBinding& binding_;
  fdds::TypeSupport support_;
  std::atomic<std::size_t> matched_{0};
  std::mutex mutex_;
  void* data_;  // one reused sample buffer: no allocation per write
};

class DdsReader final : public SampleReader, public fdds::DataReaderListener {
 public:
  DdsReader(DdsDataPlane& plane, std::string topic, const TypeBinding& binding, fdds::TypeSupport support,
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
  const TypeBinding& binding_;
  fdds::TypeSupport support_;
  ReaderEvents events_;
  std::optional<double> downsample_;
  std::optional<double> last_;
  std::atomic<std::size_t> matched_{0};
  void* data_;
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
    return Error(ErrorCode::kInvalidArgument, past_wire_limit(topic_, support_.get_type_name(), size - 4));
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

}  // namespace

Result<const RegisteredType*> DdsDataPlane::register_type(const std::string& information_type) {
  std::lock_guard<std::mutex> lock(endpoints_mutex_);  // entries of a std::map stay where they are
  auto it = registered_.find(information_type);
  if (it != registered_.end()) return &it->second;
  const TypeBinding* binding = find_binding(information_type);
  if (!types_->contains(information_type) && (binding == nullptr || !binding->device_topic)) {
    return Error(ErrorCode::kNotFound, "unknown information type '" + information_type + "'");
  }
  if (binding == nullptr) {
    return Error(ErrorCode::kNotFound, "information type '" + information_type + "' has no DDS binding");
  }
  fdds::TypeSupport support(bounded(binding->make_type()));
  if (support.register_type(participant_) != ReturnCode::RETCODE_OK) {
    return Error(ErrorCode::kInternal, "cannot register DDS type for " + information_type);
  }
  return &registered_.emplace(information_type, RegisteredType{support, binding}).first->second;
}

fdds::Topic* DdsDataPlane::acquire_topic(const std::string& name, const std::string& type_name) {
  std::lock_guard<std::mutex> lock(endpoints_mutex_);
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
  std::lock_guard<std::mutex> lock(endpoints_mutex_);
  auto it = topics_.find(topic->get_name());
  if (it == topics_.end() || --it->second.users > 0) return;
  participant_->delete_topic(it->second.topic);
  topics_.erase(it);
}

Result<std::unique_ptr<SampleWriter>> DdsDataPlane::create_writer(const std::string& topic, const std::string& type_name,
                                                                  const ConnectionQos& qos) {
  return create_writer_of("", topic, type_name, qos);
}

Result<std::unique_ptr<SampleReader>> DdsDataPlane::create_reader(const std::string& topic, const std::string& type_name,
                                                                  const ConnectionQos& qos, ReaderEvents events) {
  return create_reader_of("", topic, type_name, qos, std::move(events));
}

Result<std::unique_ptr<SampleWriter>> DdsDataPlane::create_writer_of(const std::string& robot, const std::string& topic,
                                                                     const std::string& type_name, const ConnectionQos& qos) {
  COMUTAR_ASSIGN_OR_RETURN(auto type, register_type(type_name));
  fdds::Topic* t = acquire_topic(topic, type->support.get_type_name());
  if (t == nullptr) return Error(ErrorCode::kInvalidArgument, "cannot create topic '" + topic + "' for " + type_name);
  auto w = std::make_unique<DdsWriter>(*this, topic, *type->binding, type->support);
  if (qos.profile) {
    w->writer = publisher_->create_datawriter_with_profile(t, *qos.profile, w.get(), fdds::StatusMask::all());
  } else {
    const fdds::DataWriterQos wq = writer_qos(publisher_->get_default_datawriter_qos(), qos, options_.liveliness_lease);
    w->writer = publisher_->create_datawriter(t, wq, w.get(), fdds::StatusMask::all());
  }
  if (w->writer == nullptr) {
    release_topic(t);
    return Error(ErrorCode::kInvalidArgument,
                 security_.access.why(topic, "cannot create a writer on '" + topic + "'" +
                                                 (qos.profile ? " with profile '" + *qos.profile + "'" : std::string())));
  }
  claim_for_ros(robot, w->writer->guid());
  return std::unique_ptr<SampleWriter>(std::move(w));
}

Result<std::unique_ptr<SampleReader>> DdsDataPlane::create_reader_of(const std::string& robot, const std::string& topic,
                                                                     const std::string& type_name, const ConnectionQos& qos,
                                                                     ReaderEvents events) {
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
    const fdds::DataReaderQos rq = reader_qos(subscriber_->get_default_datareader_qos(), qos, options_.liveliness_lease);
    r->reader = subscriber_->create_datareader(desc, rq, r.get(), fdds::StatusMask::all());
  }
  if (r->reader == nullptr) {
    return Error(ErrorCode::kInvalidArgument, "cannot create a reader on '" + topic + "'" +
                                                  (qos.profile ? " with profile '" + *qos.profile + "'" : std::string()));
  }
  claim_for_ros(robot, r->reader->guid());
  return std::unique_ptr<SampleReader>(std::move(r));
}

}  // namespace comutar::dds
