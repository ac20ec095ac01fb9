// A deterministic planar simulator: unicycle robots with velocity and acceleration limits and
// a circular footprint, movable boxes, a 2-D laser per robot (exact ray casting against walls,
// obstacles, boxes and other robots), odometry with noise. Fixed time step, every random source
// seeded, no DDS.
//
// Contact model (quasi-static, frictionless contacts, Coulomb friction with the floor): a robot
// driving forward into a box pushes along the contact normal with at most its push_force. The
// box moves only while the pushing forces together exceed its friction (mu m g); it then takes
// the rigid motion (translation and rotation) that best matches the pushers' normal velocities
// at their contact points. A box that would hit a wall, an obstacle, another box or a robot that
// is not pushing it stays, and so do its pushers.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <utility>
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
  double push_force = 20.0;     // N: the most it can push a box with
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
  // Its velocity now (m/s forward, rad/s counter-clockwise): what a base reports as its twist.
  std::optional<std::pair<double, double>> velocity(const std::string& robot) const;
  // A movable box's current shape and pose (by id), and all of them.
  std::optional<Obstacle> box(const std::string& id) const;
  std::vector<Obstacle> boxes() const;
  // The robots pushing a box during the last step.
  std::vector<std::string> pushers(const std::string& box) const;
  Devices devices(const std::string& robot);
  // Range to the first hit along a ray, or nullopt beyond max_range; `ignore` skips one robot.
  std::optional<double> cast(double x, double y, double angle, double max_range, const std::string& ignore = {}) const;
  // Stops the robot's laser producing (a halted sensor, for fault injection).
  void halt_laser(const std::string& robot, bool halted = true);

 private:
  struct Body;
  Body* find(const std::string& robot);
  const Body* find(const std::string& robot) const;
  struct BoxState;
  struct Intent;
  bool collides(const Body& body, double x, double y) const;  // walls, obstacles, other robots
  int box_hit(double x, double y, double r) const;            // the first box a disc overlaps, or -1
  bool box_blocked(std::size_t index, const Obstacle& moved, const std::vector<const Body*>& pushers) const;
  void push_boxes(std::vector<Intent>& intents);
  void push_box(std::size_t index, std::vector<Intent>& intents);
  Intent intend(Body& body) const;  // where the body's command takes it this step
  void place(Intent& in);           // the move applied: to the contact when blocked
  // `unit` lives for one step: it keeps the second value of each pair it draws.
  void integrate_odometry(Body& body, double moved, double turned, std::normal_distribution<double>& unit);
  double wall_distance(double x, double y, double dx, double dy) const;
  // One ray against the walls and the given shapes only (a scan prunes to those within range).
  std::optional<double> cast_among(double x, double y, double angle, double max_range,
                                   const std::vector<const Obstacle*>& obstacles,
                                   const std::vector<const Body*>& bodies) const;

  // The broad phase (disc_grid.hpp): every body filed by where it was placed last; a body moves
  // at most `reach_margin_` between two filings.
  struct Grid;
  std::unique_ptr<Grid> grid_;
  double max_radius_ = 0.0;
  static constexpr double kFilingBudget = 0.5;  // m a body may move before all are filed again
  double reach_margin_ = 0.0;
  double moved_since_filing_ = 0.0;
  std::vector<double> extents_;  // of world_.obstacles: the disc around each that holds it
  void file_bodies();
  template <class F>
  void bodies_near(double x, double y, double reach, F f) const;

  WorldSpec world_;
  double dt_;
  double time_ = 0.0;
  std::mt19937 rng_;
  std::vector<std::unique_ptr<Body>> bodies_;
  std::vector<BoxState> boxes_;
};

}  // namespace comutar::sim
