#include "dataplane/connection_qos.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace comutar {

std::string ConnectionQos::describe() const {
  std::ostringstream os;
  os << "reliability=" << (reliability == Reliability::kReliable ? "reliable" : "best_effort")
     << " durability=" << (durability == Durability::kTransientLocal ? "transient_local" : "volatile")
     << " history=keep_last(" << history_depth << ")";
  os << " deadline=" << (deadline ? std::to_string(*deadline) + "s" : std::string("infinite"));
  os << " lifespan=" << (lifespan ? std::to_string(*lifespan) + "s" : std::string("infinite"));
  if (!filter_expression.empty()) {
    os << " filter=\"" << filter_expression << "\" [";
    for (std::size_t i = 0; i < filter_parameters.size(); ++i) os << (i ? ", " : "") << filter_parameters[i];
    os << "]";
  }
  if (downsample_period) os << " downsample=" << *downsample_period << "s";
  os << " lifetime=" << (lifetime > 0 ? std::to_string(lifetime) + "s" : std::string("one answer"));
  if (profile) os << " profile=" << *profile;
  return os.str();
}

ConnectionQos derive_reader_qos(const Query& q, const InformationType& type, double producer_rate_hz) {
  ConnectionQos qos;
  // Reactive queries want the freshest data and no retransmission of stale samples;
  // deliberative ones want every sample in the window, including those sent before they joined.
  if (q.reactive()) {
    qos.reliability = Reliability::kBestEffort;
    qos.durability = Durability::kVolatile;
    qos.deadline = kDeadlineTolerance / *q.rate_hz;
  } else {
    qos.reliability = Reliability::kReliable;
    qos.durability = Durability::kTransientLocal;
  }
  // The time window bounds what is worth keeping: its length at the rate samples arrive.
  const double arrival = q.rate_hz ? *q.rate_hz : producer_rate_hz;
  if (q.time && q.time->length() > 0.0) {
    qos.lifespan = -q.time->oldest;
    const double n = arrival > 0.0 ? std::ceil(q.time->length() * arrival) : 1.0;
    qos.history_depth = static_cast<std::size_t>(std::clamp(n, 1.0, static_cast<double>(kMaxHistoryDepth)));
  } else if (!q.reactive() && !q.time) {
    qos.history_depth = kMaxHistoryDepth;  // ANY time: everything the producer still has
  }
  // Ids and positions become a content filter where the type has fields to filter on.
  std::vector<std::string> terms;
  auto param = [&](std::string value) {
    qos.filter_parameters.push_back(std::move(value));
    return "%" + std::to_string(qos.filter_parameters.size() - 1);
  };
  if (!q.ids.empty() && !type.id_field.empty()) {
    std::string any;
    for (const auto& id : q.ids) any += (any.empty() ? "" : " OR ") + type.id_field + " = " + param("'" + id + "'");
    terms.push_back(q.ids.size() > 1 ? "(" + any + ")" : any);
  }
  if (q.position && !type.x_field.empty() && !type.y_field.empty()) {
    auto num = [](double v) {
      std::ostringstream os;
      os.precision(17);
      os << v;
      return os.str();
    };
    // One parameter at a time: the order of evaluation inside one expression is unspecified.
    const std::string x0 = param(num(q.position->x0));
    const std::string x1 = param(num(q.position->x1));
    const std::string y0 = param(num(q.position->y0));
    const std::string y1 = param(num(q.position->y1));
    terms.push_back(type.x_field + " >= " + x0 + " AND " + type.x_field + " <= " + x1 + " AND " + type.y_field +
                    " >= " + y0 + " AND " + type.y_field + " <= " + y1);
  }
  for (std::size_t i = 0; i < terms.size(); ++i) qos.filter_expression += (i ? " AND " : "") + terms[i];
  if (q.rate_hz && producer_rate_hz > *q.rate_hz * (1.0 + 1e-9)) qos.downsample_period = 1.0 / *q.rate_hz;
  qos.lifetime = q.duration;
  return qos;
}

ConnectionQos derive_writer_qos(std::size_t database_depth, double database_window, double production_rate_hz) {
  ConnectionQos qos;
  qos.reliability = Reliability::kReliable;
  qos.durability = Durability::kTransientLocal;
  qos.history_depth = std::clamp<std::size_t>(database_depth, 1, kMaxHistoryDepth);
  if (database_window > 0.0) qos.lifespan = database_window;
  // A writer offers its own period; a reader asking for a rate at most the production rate
  // requests a period at least as long, which DDS accepts as compatible.
  if (production_rate_hz > 0.0) qos.deadline = kDeadlineTolerance / production_rate_hz;
  return qos;
}

}  // namespace comutar
