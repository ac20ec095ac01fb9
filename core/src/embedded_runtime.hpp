// The embedded mode: one process hosts every robot of a scenario, with one resource directory
// that resolves cross-robot and environment demands in process. Used by the demo and the tests;
// the distributed mode (one process per robot over DDS) arrives with the data plane.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "auction.hpp"
#include "catalog.hpp"
#include "manifest.hpp"
#include "plugin_loader.hpp"
#include "robot.hpp"

namespace comutar {

struct ScriptEvent {
  ScriptStep step;
  bool ok = false;
  Admission admission;  // what the ledgers said
  std::string error;    // why the step failed, when it did
};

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

  // The scenario's tasks in insertion order (stable for equal times).
  std::vector<TaskEntry> tasks_in_time_order() const;
  // The life of a task under "allocation": "auction" (paper §III-E): inserted at its time,
  // auctioned (again every second while nobody can take it), watched while it runs: a coalition
  // member that stops producing is declared failed and the task re-auctioned (the coalition
  // re-forms); a task whose progress stalls for supervision.give_up_after is given up and what
  // remains re-auctioned among the other robots; a finished task releases its coalition.
  struct TaskRecord {
    TaskSpec spec;
    double inserted = 0.0;
    enum class State { kWaiting, kPending, kRunning, kCompleted } state = State::kWaiting;
    std::optional<Bid> holder;
    double progress = 0.0;  // of the current holder
    double improved_at = 0.0;
    double next_try = 0.0;
    std::optional<double> completed_at;
    std::set<std::string> gave_up;  // robots that gave it up
    std::size_t allocations = 0;
    std::string last_refusal;  // a retry that ends the same way is not logged again
  };
  // Inserts the tasks due at t, retries pending ones, supervises running ones; returns what
  // happened, one line per event.
  std::vector<std::string> tick_tasks(Time t);
  const std::vector<TaskRecord>& task_records() const { return records_; }

 private:
  explicit EmbeddedRuntime(ScenarioManifest scenario) : scenario_(std::move(scenario)), environment_("environment") {}
  ScenarioManifest scenario_;
  ResourceLedger environment_;
  std::vector<std::unique_ptr<Robot>> robots_;
  std::vector<std::unique_ptr<AuctionParticipant>> participants_;
  InProcessMarket market_;
  std::unique_ptr<Auctioneer> auctioneer_;
  std::vector<TaskRecord> records_;
  bool records_ready_ = false;
  std::set<std::string> joined_, left_;
  void allocate(TaskRecord& r, Time t, std::vector<std::string>& log);
  // Releases the task's coalition everywhere and auctions it again (r.spec as it is now).
  void reauction(TaskRecord& r, Time t, std::vector<std::string>& log);
};

}  // namespace comutar
