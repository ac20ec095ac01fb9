// Many robots in one process (issue #20, `comutar fleet`, docs/fleet.md): one simulator holds
// their bodies in one world, one DDS participant hosts them all (DataPlane::host), and each is
// a RobotNode of its own on the wire: its own presence, ledger, topics and end of the auction.
// Robots of one fleet still talk to each other through DDS, as robots of other processes do.
//
// Threads: the caller owns the fleet and steps it; DDS and market threads call into each node
// under that node's mutex. The clock is atomic: any thread may read it.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "comutar/sim/simulator.hpp"
#include "distributed/robot_node.hpp"
#include "simhost/robot_script.hpp"
#include "simhost/ros2_body.hpp"

namespace comutar::simhost {

struct FleetRobot {
  RobotManifest manifest;
  std::optional<Pose2D> pose;  // unset: laid out on the fleet's grid
};

struct FleetOptions {
  DataPlaneOptions dds;  // the participant that hosts every robot (participant_name: default "fleet")
  // DDS Security: the folder of the robots' identities (`comutar security init`'s), each robot's
  // in <it>/<robot id>. A certificate names one robot, so each robot then has a participant of
  // its own, in this one process (its threads, not its participant, are what is shared).
  std::filesystem::path identities;
  sim::WorldSpec world;  // its walls and obstacles hold every body
  double time_step = 0.05;
  unsigned seed = 1;
  double spacing = 1.0;  // m between robots laid out on the grid
  DdsMarketOptions market;
  // The bodies are another process's (`comutar sim-server`, `comutar sim --processes`): each
  // robot's devices are its ROS 2 topics in its own namespace (Ros2Body), its clock rt/clock; the
  // fleet simulates nothing (world: what motion avoids; poses and spacing do not count). The
  // robots join the market in attach_bodies().
  bool sim_bridge = false;
  bool map_from_topic = false;   // sim_bridge: what motion avoids is rt/map's, not the world's
  std::filesystem::path script;  // a scenario whose script's steps for the fleet's robots run at their times
};

// Each manifest `copies` times, ids "<id>_<k>" (k from 1; one copy keeps the id). Errors when
// two robots end with one id.
Result<std::vector<FleetRobot>> fleet_copies(const std::vector<RobotManifest>& manifests, std::size_t copies);

class Fleet {
 public:
  // Fails with the robot and the reason: a body that does not fit the world (no free place on
  // the grid, a pose in a wall), a robot the host cannot take, a participant that cannot be made.
  static Result<std::unique_ptr<Fleet>> create(std::vector<FleetRobot> robots, const Catalog& catalog,
                                               const FleetOptions& options);
  ~Fleet();

  // What the robots say (their scripts' steps, their bodies), from the control loop's thread.
  using Say = std::function<void(const std::string& robot, const std::string& line)>;
  void on_say(Say say) { say_ = std::move(say); }
  // sim_bridge: follows rt/clock, attaches every robot's body and joins each robot to the market
  // once its device path works (Ros2Body::ready); `wait` is the discovery wait (wall clock),
  // `stop` ends it early. An error names the robot whose body did not come.
  Status attach_bodies(double wait, const std::atomic<bool>* stop);

  // One control tick: the world moves a time step, then every robot steps (its script's steps
  // due first).
  void step();
  // sim_bridge: one control tick of every robot at `t`, the clock's time.
  void step_at(double t);
  double time() const { return clock_->load(); }
  std::size_t size() const { return nodes_.size(); }
  RobotNode& node(std::size_t i) { return *nodes_[i]; }
  // The participants the robots are on: the one that hosts them all, or (identities) each robot's.
  std::vector<DataPlane*> participants();
  // "participant 'fleet' on domain 7, …", or under DDS Security "a participant per robot (DDS
  // Security), the first: participant 'r1' …".
  std::string describe();
  // Every robot leaves the market and stops its actions; the participant stays until destroyed.
  void stop();

 private:
  Fleet() = default;
  Status place(const FleetRobot& robot, const FleetOptions& options, std::size_t& next_spot);

  std::shared_ptr<std::atomic<double>> clock_ = std::make_shared<std::atomic<double>>(0.0);
  std::unique_ptr<DataPlane> host_;           // outlives the nodes
  std::unique_ptr<sim::Simulator> sim_;       // outlives the nodes' devices
  std::vector<std::unique_ptr<RobotNode>> nodes_;
  std::vector<std::unique_ptr<Ros2Body>> bodies_;  // sim_bridge: node i's body; go before the nodes
  std::vector<RobotScript> scripts_;                // node i's steps
  FleetOptions options_;
  Say say_;
  bool stopped_ = false;
};

}  // namespace comutar::simhost
