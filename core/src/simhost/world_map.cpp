#include "simhost/world_map.hpp"

#include <algorithm>
#include <cmath>

namespace comutar::simhost {
namespace {

bool inside(const sim::Obstacle& o, double x, double y) {
  const double dx = x - o.x, dy = y - o.y;
  if (o.shape == sim::Obstacle::Shape::kCircle) return dx * dx + dy * dy <= o.radius * o.radius;
  const double c = std::cos(o.theta), s = std::sin(o.theta);
  const double along = c * dx + s * dy, across = -s * dx + c * dy;
  return std::abs(along) <= 0.5 * o.length && std::abs(across) <= 0.5 * o.width;
}

}  // namespace

ros2::Odometry odometry_of(const RobotPose& pose, double linear, double angular, double t) {
  ros2::Odometry o;
  o.stamp = t;
  o.frame_id = pose.frame_id;
  o.child_frame_id = "base_link";
  o.x = pose.pose.x;
  o.y = pose.pose.y;
  o.yaw = pose.pose.theta;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) o.pose_covariance[ros2::planar_index(i, j)] = pose.covariance[3 * i + j];
  }
  o.linear = linear;
  o.angular = angular;
  return o;
}

ros2::LaserScan laser_scan_of(const RangeData& scan, double t) {
  ros2::LaserScan l;
  l.stamp = t;
  l.frame_id = "base_scan";
  l.angle_min = scan.angle_min;
  const auto beams = static_cast<float>(scan.ranges.empty() ? 0 : scan.ranges.size() - 1);
  l.angle_max = scan.angle_min + beams * scan.angle_increment;
  l.angle_increment = scan.angle_increment;
  l.time_increment = 0.0F;  // every beam at once
  l.scan_time = static_cast<float>(kScanPeriod);
  l.range_min = scan.range_min;
  l.range_max = scan.range_max;
  l.ranges = scan.ranges;
  return l;
}

ros2::OccupancyGrid occupancy_of(const sim::WorldSpec& world, float resolution) {
  // At most kMaxMapCells cells: a larger world gets coarser cells, not gigabytes of map.
  const double area = (world.x1 - world.x0) * (world.y1 - world.y0);
  resolution = std::max(resolution, static_cast<float>(std::sqrt(area / kMaxMapCells)));
  ros2::OccupancyGrid g;
  g.frame_id = "map";
  g.resolution = resolution;
  g.origin_x = world.x0;
  g.origin_y = world.y0;
  g.width = static_cast<std::uint32_t>(std::ceil((world.x1 - world.x0) / resolution - 1e-6));
  g.height = static_cast<std::uint32_t>(std::ceil((world.y1 - world.y0) / resolution - 1e-6));
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (std::uint32_t r = 0; r < g.height; ++r) {
    const double y = world.y0 + (r + 0.5) * resolution;
    for (std::uint32_t c = 0; c < g.width; ++c) {
      const double x = world.x0 + (c + 0.5) * resolution;
      for (const sim::Obstacle& o : world.obstacles) {
        if (inside(o, x, y)) {
          g.data[static_cast<std::size_t>(r) * g.width + c] = 100;
          break;
        }
      }
    }
  }
  return g;
}

}  // namespace comutar::simhost
