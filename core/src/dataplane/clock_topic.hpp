// Simulated time on the domain: ROS 2's clock topic (rt/clock, rosgraph_msgs/msg/Clock), so a
// process that is not the simulator (the dispatcher, a ROS 2 node with use_sim_time) runs on the
// simulator's time.
#pragma once

#include <cstddef>
#include <functional>

#include "comutar/result.hpp"

namespace comutar {

inline constexpr const char* kClockTopic = "rt/clock";

// The clock topic in one participant. The writer is created on the first `publish` (RELIABLE,
// VOLATILE, KEEP_LAST 1, as a ROS 2 simulator's), the reader on the first `on_time` (BEST_EFFORT,
// KEEP_LAST 1: rclcpp's ClockQoS), so a follower is not a publisher and the other way round.
class ClockTopic {
 public:
  virtual ~ClockTopic() = default;
  // Seconds of simulated time.
  virtual Status publish(double t) = 0;
  // Called on a DDS thread with every time heard; must not block. An empty callback unsets.
  virtual Status on_time(std::function<void(double)> callback) = 0;
  // Clock writers matched with this participant's reader (0 before `on_time`).
  virtual std::size_t writers() const = 0;
};

}  // namespace comutar
