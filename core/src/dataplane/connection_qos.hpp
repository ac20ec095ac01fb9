// How a query's metadata becomes the QoS of its connection (docs/qos.md has the table). Plain
// values: the DDS layer maps them onto Fast DDS QoS, and nothing here knows about DDS.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "comutar/information_type.hpp"
#include "comutar/query.hpp"

namespace comutar {

enum class Reliability { kBestEffort, kReliable };
enum class Durability { kVolatile, kTransientLocal };

// A reader may miss this many periods before its DEADLINE counts as missed: a sample that is a
// little late is jitter, a stream that stops is a failure.
inline constexpr double kDeadlineTolerance = 2.0;
inline constexpr std::size_t kMaxHistoryDepth = 1000;

struct ConnectionQos {
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  std::size_t history_depth = 1;       // KEEP_LAST depth
  std::optional<double> deadline;      // s; DEADLINE period
  std::optional<double> lifespan;      // s; LIFESPAN (writers) / oldest sample kept (readers)
  std::string filter_expression;       // content filter (DDS SQL), empty for none
  std::vector<std::string> filter_parameters;
  std::optional<double> downsample_period;  // s; done in our code (no TIME_BASED_FILTER in Fast DDS 2.x)
  double lifetime = 0.0;               // s the connection lasts; 0 = until the first answer
  // Liveliness with no lease, ROS 2's default (device topics, docs/ros2.md): a ROS 2 writer offers
  // none, and a reader asking for a lease would never match it.
  bool ros2_liveliness = false;
  std::optional<std::string> profile;  // a Fast DDS XML profile name that overrides all of the above

  // "reliability=best_effort durability=volatile depth=15 deadline=0.133s ..." for the CLI.
  std::string describe() const;
};

// The reader side of a connection serving `query` from a producer that publishes at
// `producer_rate_hz` (0 when unknown).
ConnectionQos derive_reader_qos(const Query& query, const InformationType& type, double producer_rate_hz);

// The writer side of a sensor database: it offers the strongest QoS any query may request, so
// that every reader whose query the database can serve is compatible with it.
ConnectionQos derive_writer_qos(std::size_t database_depth, double database_window, double production_rate_hz);

}  // namespace comutar
