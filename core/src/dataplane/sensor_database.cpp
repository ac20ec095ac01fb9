#include "dataplane/sensor_database.hpp"
#include "model/format.hpp"

#include <algorithm>
#include <sstream>

namespace comutar {
namespace {

bool overlaps(const Aabb& a, const Aabb& b) {
  return a.x0 <= b.x1 && b.x0 <= a.x1 && a.y0 <= b.y1 && b.y0 <= a.y1;
}

}  // namespace

SensorDatabase::SensorDatabase(DatabaseMetadata metadata, std::size_t depth, double window)
    : metadata_(std::move(metadata)), depth_(std::max<std::size_t>(depth, 1)), window_(window) {}

std::optional<std::pair<Time, Time>> SensorDatabase::interval() const {
  if (history_.empty()) return std::nullopt;
  return std::make_pair(history_.front().sample.stamp(), history_.back().sample.stamp());
}

void SensorDatabase::expire(Time now) {
  while (history_.size() > depth_) history_.pop_front();
  while (!history_.empty() && history_.front().sample.stamp() < now - window_) history_.pop_front();
}

Status SensorDatabase::insert(Record record, Time now) {
  if (record.sample.type() != metadata_.type) {
    return Error(ErrorCode::kInvalidArgument,
                 "a " + metadata_.type + " database cannot store a " + record.sample.type() + " sample");
  }
  // Keep the history ordered by stamp even if a sample arrives late.
  auto pos = std::upper_bound(history_.begin(), history_.end(), record.sample.stamp(),
                              [](Time t, const Record& r) { return t < r.sample.stamp(); });
  const Record& stored = *history_.insert(pos, std::move(record));
  const Record copy = stored;  // expire() may drop it if it is already too old
  expire(now);
  for (auto it = subscriptions_.begin(); it != subscriptions_.end();) {
    if (now > it->second.ends) {
      it = subscriptions_.erase(it);
      continue;
    }
    if (matches(it->second.query, copy, now)) deliver(it->second, copy);
    ++it;
  }
  return {};
}

void SensorDatabase::advance(Time now) {
  expire(now);
  for (auto it = subscriptions_.begin(); it != subscriptions_.end();) {
    it = now > it->second.ends ? subscriptions_.erase(it) : std::next(it);
  }
}

bool SensorDatabase::matches(const Query& q, const Record& r, Time now) const {
  if (r.sample.type() != q.type) return false;
  if (!q.ids.empty() && std::find(q.ids.begin(), q.ids.end(), r.id) == q.ids.end()) return false;
  if (q.position) {
    if (!r.where) return false;
    const auto [x, y] = *r.where;
    if (x < q.position->x0 || x > q.position->x1 || y < q.position->y0 || y > q.position->y1) return false;
  }
  if (q.time) {
    const Time t = r.sample.stamp();
    // A time-extended query's window slides with now; it is checked when each sample arrives.
    if (t < now + q.time->oldest - 1e-9 || t > now + q.time->newest + 1e-9) return false;
  }
  return true;
}

void SensorDatabase::deliver(Subscription& s, const Record& r) {
  // Fast DDS 2.x has no TIME_BASED_FILTER: downsampling to the asked rate happens here.
  if (s.query.rate_hz && s.last_delivered) {
    const double period = 1.0 / *s.query.rate_hz;
    if (r.sample.stamp() - *s.last_delivered < period - 1e-9) return;
  }
  s.last_delivered = r.sample.stamp();
  s.on_record(r);
}

Status SensorDatabase::can_serve(const Query& q, Time now) const {
  if (q.type != metadata_.type) {
    return Error(ErrorCode::kNotFound, "holds " + metadata_.type + ", not " + q.type);
  }
  if (!q.ids.empty() && !metadata_.ids.empty() &&
      std::none_of(q.ids.begin(), q.ids.end(), [&](const std::string& id) {
        return std::find(metadata_.ids.begin(), metadata_.ids.end(), id) != metadata_.ids.end();
      })) {
    return Error(ErrorCode::kNotFound, "has no data about the ids asked for");
  }
  if (q.position && metadata_.region && !overlaps(*q.position, *metadata_.region)) {
    return Error(ErrorCode::kNotFound, "produces no data in the queried region");
  }
  if (q.rate_hz && metadata_.rate_hz + 1e-9 < *q.rate_hz) {
    return Error(ErrorCode::kFailedPrecondition,
                 "produces at " + format_number(metadata_.rate_hz) + " Hz, the query asks for " + format_number(*q.rate_hz) + " Hz");
  }
  if (q.error && metadata_.error > *q.error + 1e-12) {
    return Error(ErrorCode::kFailedPrecondition,
                 "its error is " + format_number(metadata_.error) + " m, the query admits " + format_number(*q.error) + " m");
  }
  if (q.time) {
    if (-q.time->oldest > window_ + 1e-9) {
      return Error(ErrorCode::kFailedPrecondition, "keeps " + format_number(window_) + " s of history, the query reaches back " +
                                                       format_number(-q.time->oldest) + " s");
    }
    if (q.instantaneous()) {
      const bool any = std::any_of(history_.begin(), history_.end(), [&](const Record& r) { return matches(q, r, now); });
      if (!any) return Error(ErrorCode::kNotFound, "has no matching data in the time window");
    } else if (metadata_.rate_hz <= 0.0) {
      return Error(ErrorCode::kFailedPrecondition, "produces no stream for a time-extended query");
    }
  }
  return {};
}

std::vector<Record> SensorDatabase::select(const Query& q, Time now) const {
  std::vector<Record> out;
  for (const Record& r : history_) {
    if (matches(q, r, now)) out.push_back(r);
  }
  return out;
}

Result<SensorDatabase::SubscriptionId> SensorDatabase::subscribe(const Query& q, Time now, Callback on_record) {
  if (!on_record) return Error(ErrorCode::kInvalidArgument, "subscription without a callback");
  Status s = can_serve(q, now);
  if (!s.ok()) return s.error();
  const SubscriptionId id = next_id_++;
  Subscription& sub = subscriptions_.emplace(id, Subscription{q, now + q.duration, std::nullopt, std::move(on_record)})
                          .first->second;
  for (const Record& r : history_) {
    if (matches(q, r, now)) deliver(sub, r);
  }
  return id;
}

void SensorDatabase::cancel(SubscriptionId id) { subscriptions_.erase(id); }

}  // namespace comutar
