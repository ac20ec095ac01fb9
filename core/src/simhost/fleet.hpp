// Many robots in one process (issue #20, `comutar fleet`, docs/fleet.md): one simulator holds
// their bodies in one world, one DDS participant hosts them all (DataPlane::host), and each is
// a RobotNode of its own on the wire: its own presence, ledger, topics and end of the auction.
// Robots of one fleet still talk to each other through DDS, as robots of other processes do.
//
// Threads: the caller owns the fleet and steps it; DDS and market threads call into each node
// under that node's mutex. The clock is atomic: any thread may read it.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "comutar/sim/simulator.hpp"
#include "distributed/robot_node.hpp"

namespace comutar::simhost {

struct FleetRobot {
  RobotManifest manifest;
  std::optional<Pose2D> pose;  // unset: laid out on the fleet's grid
};

struct FleetOptions {
  DataPlaneOptions dds;  // the participant that hosts every robot (participant_name: default "fleet")
  sim::WorldSpec world;  // its walls and obstacles hold every body
  double time_step = 0.05;
  unsigned seed = 1;
  double spacing = 1.0;  // m between robots laid out on the grid
  DdsMarketOptions market;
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

  // One control tick: the world moves a time step, then every robot steps.
  void step();
  double time() const { return clock_->load(); }
  std::size_t size() const { return nodes_.size(); }
  RobotNode& node(std::size_t i) { return *nodes_[i]; }
  DataPlane& plane() { return *host_; }
  // Every robot leaves the market and stops its actions; the participant stays until destroyed.
  void stop();

 private:
  Fleet() = default;
  Status place(const FleetRobot& robot, const FleetOptions& options, std::size_t& next_spot);

  std::shared_ptr<std::atomic<double>> clock_ = std::make_shared<std::atomic<double>>(0.0);
  std::unique_ptr<DataPlane> host_;           // outlives the nodes
  std::unique_ptr<sim::Simulator> sim_;       // outlives the nodes' devices
  std::vector<std::unique_ptr<RobotNode>> nodes_;
  bool stopped_ = false;
};

}  // namespace comutar::simhost
