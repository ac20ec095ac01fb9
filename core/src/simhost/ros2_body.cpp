#include "simhost/ros2_body.hpp"

#include <algorithm>
#include <thread>

#include "model/format.hpp"
#include "model/names.hpp"
#include "ros2/occupancy.hpp"
#include "simhost/sim_run.hpp"

namespace comutar::simhost {

Result<std::unique_ptr<Ros2Body>> Ros2Body::attach(RobotNode& node, const RobotManifest& manifest, Ros2BodyOptions options,
                                                   std::function<double()> now, Say say) {
  std::unique_ptr<Ros2Body> body(new Ros2Body());
  body->node_ = &node;
  body->manifest_ = manifest;
  body->options_ = std::move(options);
  body->say_ = std::move(say);
  ros2::DeviceOptions device_options;
  device_options.robot = manifest.id;
  device_options.ns = body->options_.ns;
  device_options.stale_after = std::max(0.5, 5 * body->options_.time_step);
  COMUTAR_ASSIGN_OR_RETURN(body->devices_, ros2::Ros2Devices::create(node.plane(), device_options, std::move(now)));
  node.robot().set_devices(body->devices_->devices());
  return body;
}

bool Ros2Body::wait_until(const std::function<bool()>& done, Clock::time_point give_up) const {
  auto stopped = [this] { return options_.stop != nullptr && options_.stop->load(); };
  while (!done() && Clock::now() < give_up && !stopped()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

Status Ros2Body::ready(Clock::time_point odometry_by, double domain_wait, int domain) {
  ros2::Ros2Devices& d = *devices_;
  if (!wait_until([&d] { return d.odometry_heard(); }, odometry_by)) {
    return Error(ErrorCode::kNotFound, "no odometry on " + d.topic_of("odom") + " on domain " + std::to_string(domain) +
                                           (options_.sim_bridge ? " (start comutar sim-server first, or raise --wait)"
                                                                : " (is the base's driver up, in that namespace? --namespace, or raise --wait)"));
  }
  const auto rest = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::min(domain_wait, kDevicePathWait)));
  if (!wait_until([&d] { return d.scanned(); }, rest)) say_("no scan on " + d.topic_of("scan") + " yet (a halted laser?); joining without");
  if (!wait_until([&d] { return d.commands_matched(); }, rest)) {
    say_("nothing subscribes to " + d.topic_of("cmd_vel") + " yet; joining anyway");
  }
  MotionSettings motion = motion_of(manifest_, options_.world.value_or(sim::WorldSpec{}));
  if (!options_.world) {
    wait_until([&d] { return d.map().has_value(); }, rest);
    COMUTAR_RETURN_IF_ERROR(take_map(motion));
  }
  node_->robot().enable_motion(std::move(motion));
  return {};
}

// Without a world, the map is rt/map's (nav_msgs/OccupancyGrid, transient local: a map server's
// or the simulator's), taken once; without either, only what the laser sees is avoided.
Status Ros2Body::take_map(MotionSettings& motion) {
  const auto grid = devices_->map();
  if (!grid) {
    say_("no map on rt/map (and no --world): only the obstacles the laser sees are avoided");
    return {};
  }
  auto boxes = ros2::obstacles_of(*grid);
  if (!boxes) return Error(boxes.error().code(), "the map on rt/map: " + boxes.error().message());
  motion.map = std::move(*boxes);
  say_("map from rt/map: " + std::to_string(grid->width) + " x " + std::to_string(grid->height) + " cells of " +
       format_number(grid->resolution) + " m, " + std::to_string(motion.map.size()) + " obstacle boxes");
  return {};
}

void Ros2Body::fail_pose_actions(const std::string& why, double t) {
  Robot& robot = node_->robot();
  MutexLock lock(node_->mutex());  // the auction's threads look at the robot too
  for (const std::string& inst : robot.instances()) {
    auto st = robot.state(inst);
    if (!st || *st == ActionState::kFailed) continue;
    const ActionManifest* m = robot.manifest_of(inst);
    auto pose = [](const Port& p) { return p.type == "robot-pose"; };
    if (std::none_of(m->outputs.begin(), m->outputs.end(), pose) && std::none_of(m->inputs.begin(), m->inputs.end(), pose)) {
      continue;  // neither makes the pose nor moves by it
    }
    if (robot.fail(inst, why, t).ok()) failed_blind_.push_back(inst);
  }
}

void Ros2Body::watch(double t) {
  const bool stale = devices_->odometry_stale(t);
  if (stale && !stale_said_) {
    stale_said_ = true;
    const std::string why = "odometry on " + devices_->topic_of("odom") + " is stale (nothing for " +
                            format_fixed(devices_->stale_for(t), 2) + " s)";
    fail_pose_actions(why, t);
    say_(why + ": the base is stopped (zero Twist)" + (failed_blind_.empty() ? std::string() : "; failed " + join_names(failed_blind_)));
  } else if (!stale && stale_said_) {
    stale_said_ = false;
    {
      MutexLock lock(node_->mutex());
      for (const std::string& inst : failed_blind_) (void)node_->robot().recover(inst);
    }
    say_("odometry on " + devices_->topic_of("odom") + " is back" +
         (failed_blind_.empty() ? std::string() : "; " + join_names(failed_blind_) + " may take tasks again"));
    failed_blind_.clear();
  }
}

}  // namespace comutar::simhost
