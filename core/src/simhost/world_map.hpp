// The simulator's world and bodies as a ROS 2 robot stand-in publishes them (docs/ros2.md):
// odometry and scans in the standard messages, and the world's static obstacles as the
// occupancy grid a map server would serve.
#pragma once

#include "comutar/sim/world.hpp"
#include "comutar/types.hpp"
#include "dataplane/ros2_messages.hpp"

namespace comutar::simhost {

inline constexpr double kScanPeriod = 0.1;     // s: the simulated laser's 10 Hz
inline constexpr float kMapResolution = 0.05F;  // m per cell of rt/map, in a world of up to
inline constexpr double kMaxMapCells = 4e6;      // this many cells (a 100 m x 100 m one); coarser beyond

// The body's odometry at `t`: its pose in "odom", moving at (`linear`, `angular`) in "base_link".
ros2::Odometry odometry_of(const RobotPose& pose, double linear, double angular, double t);
// The simulated laser's scan at `t`, in "base_scan" (at the base's origin).
ros2::LaserScan laser_scan_of(const RangeData& scan, double t);
// The world's static obstacles (not its movable boxes, not its walls) rasterised over its area:
// a cell whose centre is inside an obstacle is occupied (100), the others free (0). The cells are
// `resolution` wide, or wider for a world of more than kMaxMapCells of them.
ros2::OccupancyGrid occupancy_of(const sim::WorldSpec& world, float resolution = kMapResolution);

}  // namespace comutar::simhost
