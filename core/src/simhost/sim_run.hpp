// The in-process bridge between the simulator and the embedded runtime: every robot of a
// scenario gets its body in the world, the simulator's devices and motion control; the run is
// recorded (trajectories, running actions, progress) and rendered as images with gnuplot.
#pragma once

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "comutar/sim/simulator.hpp"
#include "embedded/embedded_runtime.hpp"
#include "simhost/run_record.hpp"

namespace comutar::simhost {

// A robot's simulated body from its manifest: footprint (a rectangle becomes its circumscribed
// circle), kinematic limits, and the laser its read_laser instance drives.
sim::RobotSpec body_of(const RobotManifest& manifest, const Pose2D& start);
// Its motion control: footprint, limits, and the world's static obstacles as its map.
MotionSettings motion_of(const RobotManifest& manifest, const sim::WorldSpec& world);

struct SimRunOptions {
  std::filesystem::path scenario;
  std::filesystem::path out;  // folder for the log and the images; empty: none
  unsigned seed = 1;
  bool images = true;
  // Set to a signal's number (SIGTERM, SIGINT) to end the run early as it ends at its end: the
  // summary and the records written (SimRunSummary::stopped_by says so).
  const std::atomic<int>* stop_signal = nullptr;
  bool trust_plugin_paths = false;  // manifests may load plugins by path (PluginLoader::trust_manifest_paths)
};

struct SimRunSummary {
  double duration = 0;
  std::size_t ticks = 0;
  double wall_seconds = 0;
  std::vector<std::string> lines;  // human-readable results
  // Under auction: the mean progress of all tasks over time (done 1, not yet inserted 0).
  std::vector<std::pair<double, double>> task_progress;
  bool all_tasks_completed = true;  // false when a scenario's auctioned task did not complete
  int stopped_by = 0;               // the signal that ended the run early, or 0
};

class SimRun {
 public:
  static Result<std::unique_ptr<SimRun>> create(const SimRunOptions& options, const std::vector<std::string>& plugin_paths,
                                                const std::filesystem::path& shipped_plugins);
  Result<SimRunSummary> run();

 private:
  SimRun() = default;
  void record(double t);
  // The script steps and faults due at `t`, from `next` on, each logged.
  void apply_due_steps(const std::vector<ScriptStep>& steps, std::size_t& next, double t);
  void strike_due_faults(const std::vector<FaultEntry>& faults, std::size_t& next, double t);
  bool all_tasks_done() const;  // under auction: every task completed
  void summarize(SimRunSummary& summary) const;  // where each robot and box ended

  SimRunOptions options_;
  Catalog catalog_;
  std::unique_ptr<PluginLoader> loader_;
  ScenarioManifest scenario_;
  sim::WorldSpec world_;
  std::unique_ptr<sim::Simulator> simulator_;
  std::unique_ptr<EmbeddedRuntime> runtime_;
  RunRecord record_;
  std::vector<std::string> script_log_;
  std::vector<std::pair<double, double>> task_progress_;
  std::map<std::string, double> done_so_far_;  // task id -> the most of it known done
};

}  // namespace comutar::simhost
