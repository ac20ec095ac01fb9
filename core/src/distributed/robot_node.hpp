// One robot on the DDS domain (the distributed mode, one process per robot): its composed
// Robot, a sensor database per action output published on rt/<robot>/<instance>/<port>, the
// query protocol, its presence announcement, and its end of the auction (DdsMarket).
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <string>

#include "allocation/auction.hpp"
#include "plugin/catalog.hpp"
#include "dataplane/data_plane.hpp"
#include "distributed/dds_market.hpp"
#include "distributed/demand_exchange.hpp"
#include "manifest/manifest.hpp"
#include "dataplane/query_service.hpp"
#include "robot/robot.hpp"

namespace comutar {

struct RobotNodeOptions {
  DataPlaneOptions dds;
  std::size_t database_depth = 100;  // samples each sensor database keeps
  double database_window = 10.0;     // seconds each sensor database keeps
  DdsMarketOptions market;           // how long auctions and coalition requests stay open
  DemandExchangeOptions demands;     // coordination: demands on other robots' resources
  // false: the robot stays off the market (no presence, no bids) until join(), so that a robot
  // whose devices arrive later (a simulator over DDS) never bids blind.
  bool join = true;
  // Set: the robot is hosted on this plane's participant (DataPlane::host, `comutar fleet`),
  // which must outlive the node, instead of a participant of its own (of `dds`, only the
  // lease counts then: give the host's).
  DataPlane* host = nullptr;
};

class RobotNode final : public ResourceDirectory {
 public:
  // `clock` is the node's time (the simulator's in simulation); it stamps queries and databases.
  static Result<std::unique_ptr<RobotNode>> create(const RobotManifest& manifest, const Catalog& catalog,
                                                   Devices devices, const RobotNodeOptions& options,
                                                   QueryService::Clock clock);
  ~RobotNode() override;

  Robot& robot() { return *robot_; }
  DataPlane& plane() { return *plane_; }
  QueryService& queries() { return *queries_; }
  // The robot's end of the auction: it bids for announced tasks and offers its producers.
  DdsMarket& market() { return *market_; }
  AuctionParticipant& participant() { return *participant_; }
  // The lock the control loop and the auction share; hold it to look at the robot from another thread.
  Mutex& mutex() { return mutex_; }

  // Announces the robot and opens its end of the auction (done by create unless options.join is
  // false); a second call does nothing.
  Status join();
  // Activates an action instance (and the producers it needs) at time t.
  Status activate(const std::string& instance, Time t);
  // A scenario script's step for this robot, at step.at.
  ScriptEvent apply(const ScriptStep& step);
  // Leaves the auction and stops every action (releasing what it holds); the node stays on the
  // domain until destroyed. Called by the destructor.
  void stop(Time t);
  // One control tick: steps the robot, then stores and publishes every new output sample.
  void step(Time t);
  // Fencing (issue #16): a process that did not run for `paused` seconds (SIGSTOP, a starved
  // machine) calls this before its next step. From the lease on (its presence lapsed, its
  // reports went stale) the auctioneers may have given its tasks to others: it lets every task
  // go, stopping their actions and releasing what they hold, so that it never runs a task beside
  // its successor; the market sees it again as a free robot. `last_ran` is the mission time of
  // its last step before the gap (said in the log, so that who held what when can be read back).
  // Returns the tasks let go.
  std::vector<std::string> resumed_after(double paused, Time t, Time last_ran);
  double lease() const { return lease_; }
  // How many samples this node has published on `instance/port`.
  std::size_t published(const std::string& instance, const std::string& port) const;

  // Demands on another robot's resources travel to it (DemandExchange), which admits them.
  DemandExchange& demands() { return *demands_; }
  DemandTarget* ledger_of_robot(std::string_view id) override;
  DemandTarget* environment_ledger() override { return nullptr; }

 private:
  RobotNode() = default;
  struct Output {
    std::string instance, port;
    double last_stamp = -1.0;
    std::size_t count = 0;
  };
  double lease_ = 2.0;
  std::unique_ptr<DataPlane> plane_;
  std::unique_ptr<QueryService> queries_;
  std::unique_ptr<Robot> robot_;
  Mutex mutex_;
  std::unique_ptr<AuctionParticipant> participant_;
  std::unique_ptr<DdsMarket> market_;
  std::unique_ptr<DemandExchange> demands_;  // outlives robot_, which points at its proxies
  std::vector<Output> outputs_;
  // Its state on rt/comutar/robot_states, with each progress report (under the mutex).
  void publish_state(Time t) COMUTAR_REQUIRES(mutex_);
  double next_report_ = 0.0;
  std::chrono::steady_clock::time_point last_report_wall_{};
  bool state_error_logged_ = false;
  RobotPresence presence_;  // what join() announces
  DdsMarketOptions market_options_;
  const InformationTypeRegistry* types_ = nullptr;
};

// What a sample is about and where it was produced, for the sensor database's metadata checks.
Record record_of(const Sample& sample, const std::string& robot_id);

}  // namespace comutar
