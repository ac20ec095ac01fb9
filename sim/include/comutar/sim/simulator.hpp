// A deterministic planar simulator: unicycle robots with velocity and acceleration limits and
// a circular footprint, a 2-D laser per robot (exact ray casting against walls, obstacles and
// other robots), odometry with noise. Fixed time step, every random source seeded, no DDS.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "comutar/devices.hpp"
#include "comutar/sim/world.hpp"
#include "comutar/types.hpp"

namespace comutar::sim {

struct LaserSpec {
  int beams = 181;
  double fov = 3.14159265358979323846;  // rad, centred on the robot's heading
  double range_min = 0.05;
  double range_max = 8.0;
  double noise_stddev = 0.0;  // m
};

struct RobotSpec {
  std::string id{};
  Pose2D start{};
  double radius = 0.2;
  double max_linear_velocity = 0.5, max_angular_velocity = 1.5;
  double max_linear_acceleration = 1.0, max_angular_acceleration = 3.0;
  LaserSpec laser{};
  double odometry_noise = 0.0;  // stddev per metre travelled (position) and per radian (heading)
};

class Simulator {
 public:
  Simulator(WorldSpec world, double time_step, unsigned seed);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Places a robot; an error when it overlaps a wall, an obstacle or another robot.
  Status add_robot(const RobotSpec& spec);
  void step();  // advance one time step
  double time() const { return time_; }
  double time_step() const { return dt_; }
  const WorldSpec& world() const { return world_; }

  // Ground truth and sensing for one robot (by id); null devices for an unknown robot.
  std::optional<Pose2D> pose(const std::string& robot) const;
  Devices devices(const std::string& robot);
  // Range to the first hit along a ray, or nullopt beyond max_range; `ignore` skips one robot.
  std::optional<double> cast(double x, double y, double angle, double max_range, const std::string& ignore = {}) const;
  // Stops the robot's laser producing (a halted sensor, for fault injection).
  void halt_laser(const std::string& robot, bool halted = true);

 private:
  struct Body;
  Body* find(const std::string& robot);
  const Body* find(const std::string& robot) const;
  bool collides(const Body& body, double x, double y) const;
  // One ray against the walls and the given shapes only (a scan prunes to those within range).
  std::optional<double> cast_among(double x, double y, double angle, double max_range,
                                   const std::vector<const Obstacle*>& obstacles,
                                   const std::vector<const Body*>& bodies) const;

  WorldSpec world_;
  double dt_;
  double time_ = 0.0;
  std::mt19937 rng_;
  std::vector<std::unique_ptr<Body>> bodies_;
};

}  // namespace comutar::sim
