// ROS time on the wire: builtin_interfaces/msg/Time (whole seconds and nanoseconds), the stamp of
// every comutar and ROS 2 message. Times before 0 are written as 0 (neither the simulator's clock
// nor a robot's system clock goes there).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "builtin_interfaces/msg/Time.h"

namespace comutar::dds {

inline builtin_interfaces::msg::Time to_ros_time(double t) {
  builtin_interfaces::msg::Time m;
  double whole = std::floor(std::max(0.0, t));
  auto nanosec = static_cast<std::uint32_t>(std::llround((std::max(0.0, t) - whole) * 1e9));
  if (nanosec >= 1000000000U) {  // rounded up to the next second
    whole += 1.0;
    nanosec = 0;
  }
  m.sec(static_cast<std::int32_t>(whole));
  m.nanosec(nanosec);
  return m;
}

inline double from_ros_time(const builtin_interfaces::msg::Time& t) { return t.sec() + t.nanosec() * 1e-9; }

}  // namespace comutar::dds
