// Queries σ_{type,id,time,position,rate,error,duration} (paper §III-B): what a consumer asks of
// sensor databases, written in the paper's notation, e.g.
//   OBSTACLES,ANY,[0:-1s],[x0:x1,y0:y1],15Hz,1cm,20s
//   POSE,obj1,[0:-1s],ANY,15Hz,1cm,1min
// A query also says what serving it costs: its bandwidth and position demands.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "comutar/information_type.hpp"
#include "comutar/resource.hpp"
#include "comutar/result.hpp"

namespace comutar {

// A time interval relative to now, in seconds: [0:-1s] is "produced between now and 1 s ago".
struct TimeWindow {
  double newest = 0.0;  // offset of the newest admissible sample (0 = now; negative = past)
  double oldest = 0.0;  // offset of the oldest admissible sample (<= newest)
  double length() const { return newest - oldest; }
  friend bool operator==(const TimeWindow&, const TimeWindow&) = default;
};

struct Query {
  std::string type;              // information type name, normalised ("OBSTACLES" -> "obstacles")
  std::vector<std::string> ids;  // targets; empty means ANY
  std::optional<TimeWindow> time;  // nullopt means ANY
  std::optional<Aabb> position;    // where the data was produced; nullopt means ANY
  std::optional<double> rate_hz;   // required output rate; nullopt means ANY (deliberative)
  std::optional<double> error;     // maximum admissible error, metres; nullopt means ANY
  double duration = 0.0;           // seconds; 0 means instantaneous (answered once)

  bool instantaneous() const { return duration == 0.0; }
  // Reactive queries ask for a rate: they want fresh data now, not all of it.
  bool reactive() const { return rate_hz.has_value(); }

  // φ_comm of serving the query: rate × sample size, in Mb/s (0 without a rate).
  double bandwidth_mbps(std::size_t sample_bytes) const;
  // φ_pos of the producer while the query lasts: within `sensor_range` of the queried position
  // (Fig. 2), or anywhere when the query does not say where.
  Region position_demand(double sensor_range) const;

  // The paper's notation, canonical: round-trips through parse().
  std::string to_string() const;
  // Checks the fields against each other and the registry: a known type, a positive rate, a
  // window that does not end before it starts, a non-empty region, no negative error or duration.
  Status validate(const InformationTypeRegistry& types) const;

  friend bool operator==(const Query&, const Query&) = default;
};

// Parses the paper's notation. Type and keywords are case-insensitive; units: s, ms, min, h for
// times; Hz, kHz for rates; m, cm, mm for lengths; a bare number is in s, Hz or m. Several ids
// are written {a;b}; an instantaneous duration is 0 or ONCE. A malformed query is an error that
// names the column of the fault.
Result<Query> parse_query(std::string_view text);

}  // namespace comutar
