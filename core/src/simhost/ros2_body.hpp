// A robot node's body behind its standard ROS 2 topics (ros2::Ros2Devices, docs/ros2.md), as
// `comutar robot --devices ros2` and `comutar fleet --sim-bridge` attach it: the devices, the
// wait for a whole device path before the robot joins the market, the map, and the rule that a
// robot never bids or drives blind while its odometry is stale.
//
// Threads: the caller's control loop owns it; the devices hand samples over from DDS threads.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "comutar/sim/simulator.hpp"
#include "distributed/robot_node.hpp"
#include "ros2/ros2_devices.hpp"

namespace comutar::simhost {

// Seconds (wall clock) a ROS 2 robot waits for its first scan, its command topic's match and the
// map once its odometry came: a few discovery repairs at heavy loss.
inline constexpr double kDevicePathWait = 5.0;

struct Ros2BodyOptions {
  std::string ns;          // the topics' namespace; empty: the robot's id
  double time_step = 0.05; // the control period: odometry is stale after 5 of them (0.5 s at least)
  bool sim_bridge = false; // the body is `comutar sim-server`'s (said when its odometry is missing)
  // The world its motion avoids; unset: the map on rt/map, if one comes.
  std::optional<sim::WorldSpec> world;
  const std::atomic<bool>* stop = nullptr;  // set: waits end early
};

class Ros2Body {
 public:
  using Say = std::function<void(const std::string&)>;
  using Clock = std::chrono::steady_clock;

  // The devices on the node's plane, given to its robot (which stays off the market: join it
  // once ready()). `now` is the robot's clock.
  static Result<std::unique_ptr<Ros2Body>> attach(RobotNode& node, const RobotManifest& manifest,
                                                  Ros2BodyOptions options, std::function<double()> now, Say say);

  // Waits until odometry came (an error at `odometry_by`), then up to kDevicePathWait more (and no
  // later than `odometry_by` + the rest) for the first scan and a subscriber to cmd_vel (said
  // when they do not come: the robot joins anyway); then enables motion with the world or the
  // map. Under packet loss each topic is discovered on its own, and a robot awarded a task before
  // its first scan, or before the base hears its commands, would stand still.
  Status ready(Clock::time_point odometry_by, double domain_wait, int domain);

  // Once per control tick: once odometry is stale the base gets zero Twists (Ros2Devices), and
  // the actions that produce or take the robot's pose fail, so that what needs the pose re-forms
  // elsewhere (and this robot does not bid with a teammate's pose); they are recovered (idle
  // again, and may bid) when odometry comes back. Each change is said.
  void watch(double t);

  ros2::Ros2Devices& devices() { return *devices_; }
  // The devices go before the node (their readers and writers are its participant's).
  void detach() { devices_.reset(); }

 private:
  Ros2Body() = default;
  Status take_map(MotionSettings& motion);
  // The actions that make the robot's pose or move by it fail (under the node's lock).
  void fail_pose_actions(const std::string& why, double t);
  bool wait_until(const std::function<bool()>& done, Clock::time_point give_up) const;

  RobotNode* node_ = nullptr;
  RobotManifest manifest_;
  Ros2BodyOptions options_;
  Say say_;
  std::unique_ptr<ros2::Ros2Devices> devices_;
  bool stale_said_ = false;                // odometry's staleness was said (and pose actions failed)
  std::vector<std::string> failed_blind_;  // the pose actions failed for it, recovered when it is back
};

}  // namespace comutar::simhost
