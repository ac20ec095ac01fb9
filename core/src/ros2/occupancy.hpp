// A map as a ROS 2 robot gets it (nav_msgs/OccupancyGrid on rt/map) turned into the obstacles
// the position feasibility checks with FCL: occupied cells, merged into as few boxes as rows and
// columns allow (a run of cells in a row, and the same run in the rows after it, is one box).
#pragma once

#include <vector>

#include "comutar/result.hpp"
#include "dataplane/ros2_messages.hpp"
#include "feasibility/position_feasibility.hpp"

namespace comutar::ros2 {

// A cell is occupied from this probability on (nav2 map_server's occupied_thresh, 0.65); unknown
// cells (-1) are free: the robot's laser sees what the map does not know.
inline constexpr int kOccupiedFrom = 65;

// The grid's occupied cells as boxes in the grid's frame; an error when the grid is malformed
// (no cells, a resolution that is not positive, data that does not fill width x height).
Result<std::vector<ObstacleShape>> obstacles_of(const OccupancyGrid& grid, int occupied_from = kOccupiedFrom);

}  // namespace comutar::ros2
