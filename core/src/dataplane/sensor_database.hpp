// The sensor database of one action output (paper §III-B): a bounded, time-indexed history of
// samples plus the metadata m_i that tells whether it can serve a query. It answers
// instantaneous queries from its history and streams matching samples to time-extended ones,
// downsampled to the rate they asked for, until their duration ends.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "comutar/constraint.hpp"
#include "comutar/information_type.hpp"
#include "comutar/query.hpp"

namespace comutar {

struct Record {
  Sample sample;   // payload, type and stamp
  std::string id;  // the target it is about (a robot, a box); empty when not about one target
  std::optional<std::pair<double, double>> where;  // where it was produced, map frame
};

struct DatabaseMetadata {
  std::string type;
  std::vector<std::string> ids;  // targets it produces data about; empty means it does not say
  std::optional<Aabb> region;    // where its data can come from; nullopt means anywhere
  double rate_hz = 0.0;          // production rate
  double error = 0.0;            // typical error, metres
};

class SensorDatabase {
 public:
  using SubscriptionId = std::uint64_t;
  using Callback = std::function<void(const Record&)>;

  // Keeps at most `depth` samples and none older than `window` seconds.
  SensorDatabase(DatabaseMetadata metadata, std::size_t depth, double window);

  const DatabaseMetadata& metadata() const { return metadata_; }
  std::size_t size() const { return history_.size(); }
  std::size_t depth() const { return depth_; }
  double window() const { return window_; }
  // The time interval the stored data covers, [oldest stamp, newest stamp].
  std::optional<std::pair<Time, Time>> interval() const;

  // Stores a record (of this database's type), drops what falls out of depth or window, and
  // feeds every subscription that wants it.
  Status insert(Record record, Time now);
  // Drops expired data and ends subscriptions whose duration is over.
  void advance(Time now);

  // The metadata check: can this database serve `query` now? The error says why not.
  Status can_serve(const Query& query, Time now) const;
  // The instantaneous answer: stored records matching the query, oldest first.
  std::vector<Record> select(const Query& query, Time now) const;
  // A time-extended answer: the matching history first, then every new match, at most at the
  // query's rate, until now + duration. Fails when the database cannot serve the query.
  Result<SubscriptionId> subscribe(const Query& query, Time now, Callback on_record);
  void cancel(SubscriptionId id);
  std::size_t subscriptions() const { return subscriptions_.size(); }

 private:
  struct Subscription {
    Query query;
    Time ends;
    std::optional<Time> last_delivered;
    Callback on_record;
  };
  bool matches(const Query& q, const Record& r, Time now) const;
  void deliver(Subscription& s, const Record& r);
  void expire(Time now);

  DatabaseMetadata metadata_;
  std::size_t depth_;
  double window_;
  std::deque<Record> history_;  // ordered by stamp
  std::map<SubscriptionId, Subscription> subscriptions_;
  SubscriptionId next_id_ = 1;
};

}  // namespace comutar
