// The query protocol of §III-B over the data plane. Producer side: sensor databases published
// on their topics, answering the queries they can serve. Consumer side: broadcast a query,
// collect the answers, connect to one with the QoS the query implies, and have the connection
// torn down when the query's duration ends (DDS has no QoS for that).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dataplane/data_plane.hpp"
#include "dataplane/sensor_database.hpp"
#include "model/sync.hpp"

namespace comutar {

// One query's connection to one producer: a reader with the derived QoS and a lifetime.
class Connection {
 public:
  Connection(std::unique_ptr<SampleReader> reader, ConnectionQos qos, double opened_at, QueryAnswerMessage answer);
  const ConnectionQos& qos() const { return qos_; }
  const QueryAnswerMessage& answer() const { return answer_; }
  bool open() const;
  // Instantaneous queries end after their first sample; time-extended ones at opened + duration.
  bool expired(double now) const;
  void close();
  std::size_t matched_writers() const;

 private:
  friend class QueryService;
  mutable Mutex mutex_;
  std::unique_ptr<SampleReader> reader_ COMUTAR_GUARDED_BY(mutex_);
  ConnectionQos qos_;
  double opened_at_;
  QueryAnswerMessage answer_;
  std::atomic<bool> got_sample_{false};
};

class QueryService {
 public:
  // How often ask() repeats its broadcast while it waits for answers. Producers answer every
  // repeat; the consumer keeps one answer per producer database.
  static constexpr std::chrono::milliseconds kQueryRepeat{100};

  using Clock = std::function<double()>;
  // `clock` gives seconds; by default a steady wall clock.
  QueryService(DataPlane& plane, const InformationTypeRegistry& types, std::string robot_id, Clock clock = {});
  ~QueryService();
  QueryService(const QueryService&) = delete;
  QueryService& operator=(const QueryService&) = delete;

  double now() const { return clock_(); }
  const std::string& robot_id() const { return robot_id_; }

  // Producer side. The database's metadata says what it can serve.
  Status publish(const std::string& instance, const std::string& port, std::shared_ptr<SensorDatabase> database);
  Status feed(const std::string& instance, const std::string& port, Record record);

  // Consumer side. Validates the query, broadcasts it, and returns the accepting answers that
  // arrive within `timeout` seconds (fewer than `enough` keeps waiting until the timeout).
  Result<std::vector<QueryAnswerMessage>> ask(const Query& query, double timeout, std::size_t enough = SIZE_MAX);
  // Opens a connection to an answering producer with the QoS derived from the query. The time
  // window is enforced on the producer's side (LIFESPAN, history depth): stamps come from the
  // producer's clock. Nothing is delivered after the duration ends.
  // `latest_only`: the consumer keeps the newest sample and nothing else (a coalition member's
  // input), so the connection is best effort, volatile, one deep, whatever the query's kind: a
  // reliable, in-order one holds every later sample back behind a lost one.
  Result<std::shared_ptr<Connection>> connect(const Query& query, const QueryAnswerMessage& answer, ReaderEvents events,
                                              bool latest_only = false);
  // Closes the connections whose duration is over; returns how many it closed.
  std::size_t tick();

  // Queries this producer refused to answer because they were malformed (for diagnostics).
  std::size_t malformed_queries() const { return malformed_.load(); }

 private:
  struct Published {
    std::string instance, port;
    std::shared_ptr<SensorDatabase> database;
    std::unique_ptr<SampleWriter> writer;
  };
  void handle_query(const QueryRequestMessage& request);
  void handle_answer(const QueryAnswerMessage& answer);

  DataPlane& plane_;
  const InformationTypeRegistry& types_;
  std::string robot_id_;
  Clock clock_;
  Mutex mutex_;  // the service's book below; never held while sending
  std::vector<Published> published_ COMUTAR_GUARDED_BY(mutex_);
  std::vector<std::weak_ptr<Connection>> connections_ COMUTAR_GUARDED_BY(mutex_);
  std::atomic<std::uint64_t> next_query_{1};
  std::atomic<std::size_t> malformed_{0};
  // Answers being collected, by query id.
  std::condition_variable answers_changed_;
  std::map<std::string, std::vector<QueryAnswerMessage>> pending_ COMUTAR_GUARDED_BY(mutex_);
  // malformed queries already counted (repeats are not)
  std::deque<std::string> malformed_ids_ COMUTAR_GUARDED_BY(mutex_);
};

}  // namespace comutar
