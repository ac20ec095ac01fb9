// A framework message topic with one writer and one reader in this participant, RELIABLE and
// VOLATILE (the query, auction, demand and task request topics), or a table: TRANSIENT_LOCAL,
// KEEP_LAST 1 per instance of a keyed type, no bound on instances (the task table).
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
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
#include <fastdds/rtps/common/InstanceHandle.h>
#include <spdlog/spdlog.h>

#include "dds/recipient_filter.hpp"
#include "dds/wire_limits.hpp"

namespace comutar::dds {

namespace fdds = eprosima::fastdds::dds;

// How often a reliable writer with unacknowledged samples sends a heartbeat. A reader asks for
// a lost sample only when a heartbeat tells it what it missed, and delivers nothing behind the
// gap until the sample is repaired: at Fast DDS's default of 3 s, one lost datagram holds an
// auction's bids past their window and a robot's reports past the staleness window. 0.1 s
// repairs a loss in a few tenths of a second at 30 % loss; the heartbeats stop once everything
// is acknowledged. A period that a loaded XML profile set is kept.
inline constexpr double kHeartbeatPeriod = 0.1;
inline void repaired_quickly(fdds::DataWriterQos& q) {
  auto& times = q.reliable_writer_qos().times;
  if (times.heartbeatPeriod == eprosima::fastrtps::rtps::WriterTimes().heartbeatPeriod) {
    times.heartbeatPeriod = eprosima::fastrtps::Duration_t(kHeartbeatPeriod);
  }
}

// Which topics this participant writes. Without DDS Security, all; with it, those its role's
// permissions grant (security/roles.hpp): a writer on any other is created only when something
// is written there, and access control refuses it.
struct WriteAccess {
  std::function<bool(const std::string& topic)> granted;  // empty: every topic
  std::string who;  // "participant 'r1' (role robot, /etc/comutar/r1/permissions.xml)"
  bool now(const std::string& topic) const { return !granted || granted(topic); }
  // Why a write on `topic` failed: `otherwise`, or that access control refused it.
  std::string why(const std::string& topic, std::string otherwise) const {
    if (now(topic)) return otherwise;
    return "access control refused: " + who + " may not write " + topic + " (DDS Security permissions)";
  }
};

// The participant (its GUID prefix) an endpoint that matched or unmatched belongs to.
using ParticipantKey = std::array<eprosima::fastrtps::rtps::octet, 12>;
inline ParticipantKey participant_of(const fdds::InstanceHandle_t& endpoint) {
  ParticipantKey key{};
  const auto guid = eprosima::fastrtps::rtps::iHandle2GUID(endpoint);
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), key.begin());
  return key;
}
// A participant as the data plane names it (dataplane/provenance.hpp's PeerId): its GUID prefix in hex.
inline std::string peer_id(const ParticipantKey& key) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (auto b : key) {
    out += kHex[(b >> 4) & 0xf];
    out += kHex[b & 0xf];
  }
  return out;
}
// The other way: nullopt unless `peer` is 24 hex digits.
inline std::optional<ParticipantKey> participant_key(const std::string& peer) {
  ParticipantKey key{};
  if (peer.size() != 2 * key.size()) return std::nullopt;
  auto digit = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < key.size(); ++i) {
    const int hi = digit(peer[2 * i]), lo = digit(peer[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    key[i] = static_cast<eprosima::fastrtps::rtps::octet>(hi * 16 + lo);
  }
  return key;
}

// Which participants have an endpoint matched with one of ours, from the matched statuses'
// last handle and count change (Fast DDS 2.9 does not implement get_matched_publications).
class MatchedParticipants {
 public:
  void change(const fdds::InstanceHandle_t& endpoint, int32_t count_change) {
    if (count_change == 0) return;
    std::lock_guard<std::mutex> lock(mutex_);
    int& n = counts_[participant_of(endpoint)];
    n += count_change;
    if (n <= 0) counts_.erase(participant_of(endpoint));
  }
  bool has(const ParticipantKey& p) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return counts_.count(p) != 0;
  }

 private:
  mutable std::mutex mutex_;
  std::map<ParticipantKey, int> counts_;
};

enum class ChannelKind { kMessages, kTable };

template <class Msg, class PubSub>
class Channel final : public fdds::DataReaderListener, public fdds::DataWriterListener {
 public:
  // `depth` bounds the samples kept for a slow reader: past it, RELIABLE KEEP_LAST drops the oldest.
  // A `recipient` makes the reader a content filter, "recipient = '' OR recipient = <it>" (or,
  // hosting, "... MATCH <the hosted set>", see set_recipients): the writers then send it only what
  // is for everyone or for it (writer-side filtering, this participant's own writers included).
  using Kind = ChannelKind;
  // `write_now` false: the writer is created on the first write, not now (under DDS Security,
  // a topic this participant's permissions do not grant: access control refuses it then).
  bool start(fdds::DomainParticipant* participant, fdds::Publisher* pub, fdds::Subscriber* sub, const char* name,
             int32_t depth = 100, const RecipientSelection& recipient = {}, Kind kind = Kind::kMessages,
             bool write_now = true) {
    publisher_ = pub;
    subscriber_ = sub;
    type_ = fdds::TypeSupport(wire_type<PubSub>());
    if (type_.register_type(participant) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return false;
    topic_ = participant->create_topic(name, type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic_ == nullptr) return false;
    fdds::TopicDescription* read_from = topic_;
    if (recipient.any()) {
      const bool set = recipient.hosting;
      filtered_ = participant->create_contentfilteredtopic(
          std::string(name) + "/for_" + (set ? std::string("hosted") : recipient.one), topic_,
          set ? kRecipientSetFilterExpression : kRecipientFilterExpression,
          {set ? recipients_pattern({}) : "'" + recipient.one + "'"}, kRecipientFilterClass);
      if (filtered_ == nullptr) return false;
      read_from = filtered_;
    }
    fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = depth;
    wq.writer_resource_limits().reader_filters_allocation.maximum = 4096;  // filter for every robot's reader
    if (kind == Kind::kTable) as_table(wq);
    bounded_history(wq, wq.history().depth, kind == Kind::kTable);
    repaired_quickly(wq);
    writer_qos_ = wq;
    if (write_now && !create_writer()) return false;
    fdds::DataReaderQos rq = sub->get_default_datareader_qos();
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rq.history().depth = depth;
    if (kind == Kind::kTable) as_table(rq);
    bounded_history(rq, rq.history().depth, kind == Kind::kTable);
    keep_unread_ = kind == Kind::kTable;
    fdds::StatusMask mask = fdds::StatusMask::data_available();
    mask << fdds::StatusMask::subscription_matched();
    reader_ = sub->create_datareader(read_from, rq, this, mask);
    return reader_ != nullptr;
  }
  // Before this channel goes: its reader and writer are deleted, which waits for a callback a DDS
  // thread is running in it (Fast DDS holds the endpoint's lock while it calls the listener), so
  // no thread is in or enters this channel once stop() returned. Only unsetting the listeners
  // would leave a callback already running to read a destroyed channel (a short-lived
  // `comutar task` client crashed so at exit, under load).
  void stop() {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      subscriber_->delete_datareader(reader_);
      reader_ = nullptr;
    }
    std::lock_guard<std::mutex> lock(writer_mutex_);
    writer_refused_ = true;  // no writer is created once stopped
    if (fdds::DataWriter* w = writer_.exchange(nullptr); w != nullptr) {
      w->set_listener(nullptr);
      publisher_->delete_datawriter(w);
    }
  }
  // False when the writer could not be created or the message is past the topic's wire limit
  // (logged with the sizes: a bug or a task too large, never to go silently).
  bool write(Msg& m) {
    if (const std::uint32_t size = type_->getSerializedSizeProvider(&m)(); size > type_->m_typeSize) {
      spdlog::error("{}", past_wire_limit(topic_->get_name(), type_.get_type_name(), size - 4));
      return false;
    }
    fdds::DataWriter* w = writer_.load();
    if (w == nullptr) {
      std::lock_guard<std::mutex> lock(writer_mutex_);
      if (writer_ == nullptr && (publisher_ == nullptr || writer_refused_ || !create_writer())) return false;
      w = writer_.load();
    }
    return w->write(&m);
  }
  // Waits up to `seconds` until every matched reader acknowledged what was written.
  bool wait_acked(double seconds) const {
    fdds::DataWriter* w = writer_.load();
    return w == nullptr || w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(seconds)) ==
                                     eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  bool has_writer() const { return writer_.load() != nullptr; }
  // Readers of this channel's writer (this participant's own included).
  std::size_t matched() const { return matched_.load(); }
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_ = static_cast<std::size_t>(std::max(0, s.current_count));
    readers_of_.change(s.last_subscription_handle, s.current_count_change);
  }
  // Whether what goes between participant `p` and this one on this topic arrives: p's reader is
  // matched with our writer (if we write here), and p's writer with our reader (if `p_writes`:
  // under DDS Security a role writes only some topics).
  bool matched_both_ways(const ParticipantKey& p, bool p_writes = true) const {
    return (!has_writer() || readers_of_.has(p)) && (!p_writes || writers_of_.has(p));
  }
  // A hosting participant's reader: what is for one of `names` (and for everyone) from now on.
  bool set_recipients(const std::vector<std::string>& names) {
    return filtered_ != nullptr && filtered_->set_expression_parameters({recipients_pattern(names)}) ==
                                       eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  // Whether our writer reaches a reader of participant `p`, and its writer ours.
  bool reaches(const ParticipantKey& p) const { return readers_of_.has(p); }
  bool hears(const ParticipantKey& p) const { return writers_of_.has(p); }
  // Writers matched with this channel's reader (this participant's own included).
  std::size_t matched_writers() const { return matched_writers_.load(); }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched_writers_ = static_cast<std::size_t>(std::max(0, s.current_count));
    writers_of_.change(s.last_publication_handle, s.current_count_change);
  }
  // Once this returns, the old callback is not running and will not be called (unless the
  // callback itself set a new one: then it finishes its own run).
  void on_message(std::function<void(const Msg&)> cb) {
    if (!cb) return on_message_from({});
    on_message_from([cb = std::move(cb)](const Msg& m, const ParticipantKey&) { cb(m); });
  }
  // The same, with the participant that wrote each message.
  // A table's entries that came while no callback was set are delivered to the first one set
  // (TRANSIENT_LOCAL entries arrive right after matching, maybe before the callback is); other
  // messages that find no callback are dropped.
  void on_message_from(std::function<void(const Msg&, const ParticipantKey&)> cb) {
    const bool set = static_cast<bool>(cb);
    {
      std::unique_lock<std::mutex> running(dispatch_, std::defer_lock);
      if (dispatching_.load() != std::this_thread::get_id()) running.lock();
      std::lock_guard<std::mutex> lock(mutex_);
      callback_ = std::move(cb);
    }
    // Not under dispatch_: a DDS thread holds the reader's lock while it waits for dispatch_.
    if (set && keep_unread_ && reader_ != nullptr) deliver_all(reader_);
  }
  template <class Qos>
  static void as_table(Qos& q) {
    q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.history().depth = 1;  // per entry; bounded_history bounds the entries
  }
  void on_data_available(fdds::DataReader* r) override {
    std::lock_guard<std::mutex> running(dispatch_);
    dispatching_ = std::this_thread::get_id();
    deliver_all(r);
    dispatching_ = std::thread::id();
  }

 private:
  // Once refused (access control), not tried again: each attempt would log the refusal.
  bool create_writer() {
    writer_ = publisher_->create_datawriter(topic_, writer_qos_, static_cast<fdds::DataWriterListener*>(this),
                                            fdds::StatusMask::publication_matched());
    writer_refused_ = writer_ == nullptr;
    return !writer_refused_;
  }
  void deliver_all(fdds::DataReader* r) {
    Msg m;
    fdds::SampleInfo info;
    for (;;) {
      std::function<void(const Msg&, const ParticipantKey&)> cb;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        cb = callback_;
      }
      if (!cb && keep_unread_) break;  // a table's entries wait in the reader for the callback to come
      if (r->take_next_sample(&m, &info) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) break;
      if (info.valid_data && cb) cb(m, participant_of(info.publication_handle));
    }
  }
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::TypeSupport type_;
  fdds::Topic* topic_ = nullptr;
  fdds::ContentFilteredTopic* filtered_ = nullptr;
  fdds::DataWriterQos writer_qos_;
  std::mutex writer_mutex_;  // creating or deleting the writer
  bool writer_refused_ = false;
  std::atomic<fdds::DataWriter*> writer_{nullptr};
  fdds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::function<void(const Msg&, const ParticipantKey&)> callback_;
  bool keep_unread_ = false;
  std::mutex dispatch_;  // held while the callback runs
  std::atomic<std::thread::id> dispatching_{};
  std::atomic<std::size_t> matched_{0};
  std::atomic<std::size_t> matched_writers_{0};
  MatchedParticipants readers_of_, writers_of_;  // remote endpoints' participants
};

}  // namespace comutar::dds
