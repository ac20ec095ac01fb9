// The embedded mode: one process hosts every robot of a scenario, with one resource directory
// that resolves cross-robot and environment demands in process. Used by the demo and the tests;
// the distributed mode (one process per robot over DDS) arrives with the data plane.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "allocation/auction.hpp"
#include "plugin/catalog.hpp"
#include "manifest/manifest.hpp"
#include "plugin/plugin_loader.hpp"
#include "robot/robot.hpp"
#include "allocation/task_supervisor.hpp"

namespace comutar {

class EmbeddedRuntime final : public ResourceDirectory {
 public:
  // Loads every robot's plugins (its plugin_paths first, then the loader's search paths) and
  // composes the robots; every robot's problems are reported together.
  // `devices` gives each robot its sensors and drive (the simulator's, in simulation).
  using DeviceProvider = std::function<Devices(const RobotPlacement&)>;
  static Result<std::unique_ptr<EmbeddedRuntime>> create(const ScenarioManifest& scenario, PluginLoader& loader,
                                                         const Catalog& catalog, const DeviceProvider& devices = {});

  ~EmbeddedRuntime() override;
  EmbeddedRuntime(const EmbeddedRuntime&) = delete;
  EmbeddedRuntime& operator=(const EmbeddedRuntime&) = delete;

  ResourceLedger* ledger_of_robot(std::string_view robot_id) override;
  ResourceLedger* environment_ledger() override { return &environment_; }

  Robot* robot(std::string_view id);
  const std::vector<std::unique_ptr<Robot>>& robots() const { return robots_; }
  const ScenarioManifest& scenario() const { return scenario_; }

  // (robot, instance) pairs whose action can accomplish tasks of `kind`.
  std::vector<std::pair<std::string, std::string>> capable_of(std::string_view kind) const;

  // Runs the scenario's script in time order (stable for equal times), reporting each step.
  std::vector<ScriptEvent> run_script(const std::function<void(const ScriptEvent&)>& on_event = {});
  // The scenario's script in time order (stable for equal times).
  std::vector<ScriptStep> script_in_time_order() const;
  // Carries out one script step now.
  ScriptEvent apply(const ScriptStep& step);

  // The life of a task under "allocation": "auction" (TaskSupervisor), with robots joining at
  // their join_at and leaving at their leave_at.
  using TaskRecord = comutar::TaskRecord;
  // Inserts the tasks due at t, retries pending ones, supervises running ones; returns what
  // happened, one line per event.
  std::vector<std::string> tick_tasks(Time t);
  const std::vector<TaskRecord>& task_records() const {
    static const std::vector<TaskRecord> none;
    return supervisor_ ? supervisor_->records() : none;
  }

 private:
  explicit EmbeddedRuntime(ScenarioManifest scenario) : scenario_(std::move(scenario)), environment_("environment") {}
  ScenarioManifest scenario_;
  ResourceLedger environment_;
  std::vector<std::unique_ptr<Robot>> robots_;
  std::vector<std::unique_ptr<AuctionParticipant>> participants_;
  InProcessMarket market_;
  std::unique_ptr<Auctioneer> auctioneer_;
  class Observer;
  std::unique_ptr<TaskObserver> observer_;
  std::unique_ptr<TaskSupervisor> supervisor_;
  std::set<std::string> joined_, left_;
};

}  // namespace comutar
