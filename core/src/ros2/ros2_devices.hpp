// A robot's body behind its standard ROS 2 topics (`comutar robot --devices ros2`, docs/ros2.md):
// odometry from rt/<ns>/odom (nav_msgs/Odometry), the laser from rt/<ns>/scan
// (sensor_msgs/LaserScan), the drive on rt/<ns>/cmd_vel (geometry_msgs/Twist), the map from
// rt/map (nav_msgs/OccupancyGrid). A real base's driver, a ROS 2 simulator and `comutar
// sim-server` all serve them; the robot's actions see the SDK's devices and run unchanged.
//
// A robot never drives blind: once no odometry has come for `stale_after` seconds of the robot's
// clock, the pose is unavailable and the drive sends a zero Twist whatever it is told, until
// odometry comes again. Threads: DDS threads hand samples over under the mutex; every method is
// safe from any thread.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "comutar/devices.hpp"
#include "dataplane/data_plane.hpp"
#include "dataplane/ros2_messages.hpp"

namespace comutar::ros2 {

struct DeviceOptions {
  std::string robot;        // the robot's id: RobotPose::robot_id
  std::string ns;           // the topics' namespace; empty: the robot's id
  double stale_after = 0.5;  // s of the robot's clock without odometry before it is stale
  double scan_stale_after = 0.5;  // s without a scan before the laser gives nothing
};

class Ros2Devices {
 public:
  // `now` is the robot's clock (ROS time: simulated on rt/clock, or the system's).
  static Result<std::unique_ptr<Ros2Devices>> create(DataPlane& plane, const DeviceOptions& options,
                                                     std::function<double()> now);
  ~Ros2Devices();
  Devices devices();

  std::string topic_of(const char* device) const;  // "rt/<ns>/odom", "rt/<ns>/scan", "rt/<ns>/cmd_vel"
  bool odometry_heard() const;
  bool scanned() const;
  bool commands_matched() const;  // the base subscribes to cmd_vel
  std::optional<OccupancyGrid> map() const;  // the newest on rt/map

  // Once per control tick: whether odometry has gone stale at `t` (or never came). The first
  // tick it is stale, a zero Twist goes out; the drive keeps sending zero from then on.
  bool odometry_stale(double t);
  // How long it has been stale at `t` (0 while fresh).
  double stale_for(double t) const;

 private:
  Ros2Devices() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A LaserScan as the SDK's RangeData: taken from `odom`'s pose (the laser at the base's origin),
// in odometry's frame; a range that is not a finite number is written +inf (no return).
RangeData range_data_of(const LaserScan& scan, const Odometry& odom);
// Odometry as the SDK's RobotPose of `robot`: the planar pose, and the (x, y, yaw) covariance.
RobotPose robot_pose_of(const Odometry& odom, const std::string& robot);

}  // namespace comutar::ros2
