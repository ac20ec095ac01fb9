#include "simhost/sim_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "model/format.hpp"
#include "plugin/plugin_loader.hpp"

namespace comutar::simhost {
sim::RobotSpec body_of(const RobotManifest& m, const Pose2D& start) {
  sim::RobotSpec s;
  s.id = m.id;
  s.start = start;
  s.radius = m.footprint.shape == "circle" ? m.footprint.radius : 0.5 * std::hypot(m.footprint.length, m.footprint.width);
  s.max_linear_velocity = m.kinematics.max_linear_velocity;
  s.max_angular_velocity = m.kinematics.max_angular_velocity;
  s.max_linear_acceleration = m.kinematics.max_linear_acceleration;
  s.max_angular_acceleration = m.kinematics.max_angular_acceleration;
  s.push_force = m.kinematics.max_push_force;
  for (const auto& a : m.actions) {
    if (a.action != "read_laser") continue;
    if (auto it = a.params.find("beams"); it != a.params.end() && std::holds_alternative<std::int64_t>(it->second)) {
      s.laser.beams = static_cast<int>(std::get<std::int64_t>(it->second));
    }
  }
  return s;
}

MotionSettings motion_of(const RobotManifest& manifest, const sim::WorldSpec& world) {
  MotionSettings m;
  m.footprint_radius = body_of(manifest, Pose2D{}).radius;
  m.window.horizon_steps = 20;  // 2 s: fewer local minima behind obstacles than 1 s
  const KinematicsSpec& k = manifest.kinematics;
  m.limits = {k.max_linear_velocity, k.max_angular_velocity, k.max_linear_acceleration, k.max_angular_acceleration, false};
  for (const auto& o : world.obstacles) {
    m.map.push_back({o.shape == sim::Obstacle::Shape::kCircle ? ObstacleShape::Kind::kCircle : ObstacleShape::Kind::kBox,
                     o.x, o.y, o.radius, o.length, o.width, o.theta});
  }
  return m;
}

Result<std::unique_ptr<SimRun>> SimRun::create(const SimRunOptions& options, const std::vector<std::string>& plugin_paths,
                                               const std::filesystem::path& shipped_plugins) {
  std::unique_ptr<SimRun> run(new SimRun());
  run->options_ = options;
  COMUTAR_ASSIGN_OR_RETURN(run->scenario_, load_scenario_manifest(options.scenario).result());
  if (run->scenario_.world.empty()) {
    return Error(ErrorCode::kInvalidArgument, options.scenario.string() + ": a simulated scenario needs a \"world\"");
  }
  const auto world_file = options.scenario.parent_path() / run->scenario_.world;
  COMUTAR_ASSIGN_OR_RETURN(auto world, sim::load_world(world_file));
  run->world_ = world;
  run->simulator_ = std::make_unique<sim::Simulator>(run->world_, run->scenario_.time_step, options.seed);
  for (std::size_t i = 0; i < run->scenario_.robots.size(); ++i) {
    const RobotPlacement& place = run->scenario_.robots[i];
    Status s = run->simulator_->add_robot(body_of(place.robot, place.pose.value_or(Pose2D{})));
    if (!s.ok()) {
      return Error(s.error().code(), options.scenario.string() + ": /robots/" + std::to_string(i) + "/pose: " + s.message());
    }
  }
  for (std::size_t i = 0; i < run->scenario_.faults.size(); ++i) {
    const std::string& who = run->scenario_.faults[i].robot;
    if (!run->simulator_->pose(who)) {
      return Error(ErrorCode::kInvalidArgument,
                   options.scenario.string() + ": /faults/" + std::to_string(i) + "/robot: no robot '" + who + "'");
    }
  }
  run->loader_ = std::make_unique<PluginLoader>(run->catalog_);
  run->loader_->trust_manifest_paths(options.trust_plugin_paths);
  for (const auto& p : plugin_paths) run->loader_->add_search_path(p);
  if (!shipped_plugins.empty()) run->loader_->add_search_path(shipped_plugins);
  auto runtime = EmbeddedRuntime::create(run->scenario_, *run->loader_, run->catalog_,
                                         [sim = run->simulator_.get()](const RobotPlacement& place) {
                                           return sim->devices(place.robot.id);
                                         });
  if (!runtime) return runtime.error();
  run->runtime_ = std::move(*runtime);
  run->record_.motion = true;
  for (const auto& place : run->scenario_.robots) run->record_.robots.push_back(place.robot.id);
  mark_tasks(run->scenario_, run->record_);
  // Every robot knows the world's static obstacles (its map) and drives with motion control.
  for (const auto& place : run->scenario_.robots) {
    run->runtime_->robot(place.robot.id)->enable_motion(motion_of(place.robot, run->world_));
  }
  return run;
}

void SimRun::record(double t) {
  for (const auto& robot : runtime_->robots()) {
    const Pose2D p = *simulator_->pose(robot->id());
    std::string names;
    std::size_t active = 0;
    for (const auto& inst : robot->instances()) {
      if (*robot->state(inst) != ActionState::kActive) continue;
      names += (active++ ? "|" : "") + inst;
      if (!robot->manifest_of(inst)->tasks.empty()) record_.progress.push_back({t, robot->id(), inst, robot->progress(inst)});
    }
    record_.rows.push_back({t, robot->id(), p, active, names, robot->last_motion()});
  }
  for (const sim::Obstacle& b : simulator_->boxes()) record_.boxes.push_back({t, b});
  const auto& records = runtime_->task_records();
  if (!records.empty()) {
    double sum = 0.0;
    // A task's progress never goes back (paper §III-E): re-auctioned over what remains, it keeps
    // what was done, as across processes (SimServer::record).
    for (const auto& r : records) {
      double& done = done_so_far_[r.spec.id];
      done = std::max(done, r.state == EmbeddedRuntime::TaskRecord::State::kCompleted ? 1.0 : r.progress);
      sum += done;
    }
    task_progress_.emplace_back(t, sum / static_cast<double>(records.size()));
  }
}

void SimRun::apply_due_steps(const std::vector<ScriptStep>& steps, std::size_t& next, double t) {
  while (next < steps.size() && steps[next].at <= t + 1e-9) {
    ScriptStep s = steps[next++];
    s.at = t;
    script_log_.push_back(describe(runtime_->apply(s)));
  }
}

void SimRun::strike_due_faults(const std::vector<FaultEntry>& faults, std::size_t& next, double t) {
  while (next < faults.size() && faults[next].at <= t + 1e-9) {
    const FaultEntry& f = faults[next++];
    simulator_->halt_laser(f.robot);
    std::ostringstream line;
    line << "t=" << std::fixed << std::setprecision(1) << t << " fault: " << f.robot << "'s " << f.halt << " halted";
    script_log_.push_back(line.str());
    record_.faults.push_back(t);
  }
}

bool SimRun::all_tasks_done() const {
  const auto& records = runtime_->task_records();
  return !records.empty() && std::all_of(records.begin(), records.end(), [](const EmbeddedRuntime::TaskRecord& r) {
           return r.state == EmbeddedRuntime::TaskRecord::State::kCompleted;
         });
}

void SimRun::summarize(SimRunSummary& summary) const {
  for (const auto& robot : runtime_->robots()) {
    const Pose2D p = *simulator_->pose(robot->id());
    std::ostringstream line;
    line << std::fixed << std::setprecision(2) << robot->id() << " at (" << p.x << ", " << p.y << ")";
    for (const auto& inst : robot->instances()) {
      if (!robot->manifest_of(inst)->tasks.empty() && *robot->state(inst) == ActionState::kActive) {
        line << ", " << inst << " " << std::setprecision(0) << 100.0 * robot->progress(inst) << "%" << std::setprecision(2);
      }
    }
    const MotionReport& m = robot->last_motion();
    line << motion_summary(robot->stall_log().size(), m.stopped_because, m.still_for, m.still_because);
    summary.lines.push_back(line.str());
  }
  if (scenario_.allocation == "auction") {
    const auto records = runtime_->task_records();
    std::vector<std::string> lines = task_summary(records);
    bool inserted_all = true;  // a run stopped early (a signal) may end before a task's time
    for (const auto& task : scenario_.tasks) {
      if (std::any_of(records.begin(), records.end(), [&](const TaskRecord& r) { return r.spec.id == task.id; })) continue;
      inserted_all = false;
      lines.insert(lines.end() - 1, "task " + task.id + ": not inserted (due at t=" + format_fixed(task.at) + ")");
    }
    if (!inserted_all) lines.back() = "not every task completed";
    for (std::string& line : lines) summary.lines.push_back(std::move(line));
    summary.all_tasks_completed = inserted_all && (records.empty() || all_tasks_done());
  }
  for (const sim::Obstacle& b : simulator_->boxes()) {
    std::ostringstream line;
    const sim::Obstacle& start = std::find_if(world_.boxes.begin(), world_.boxes.end(), [&](const sim::MovableBox& m) {
                                   return m.shape.id == b.id;
                                 })->shape;
    line << std::fixed << std::setprecision(3) << "box " << b.id << " at (" << b.x << ", " << b.y << ", " << b.theta
         << " rad), moved " << std::hypot(b.x - start.x, b.y - start.y) << " m";
    summary.lines.push_back(line.str());
  }
}

Result<SimRunSummary> SimRun::run() {
  SimRunSummary summary;
  const std::vector<ScriptStep> steps = runtime_->script_in_time_order();
  std::size_t next_step = 0;
  const bool auctions = scenario_.allocation == "auction";
  std::vector<FaultEntry> faults = scenario_.faults;
  std::stable_sort(faults.begin(), faults.end(), [](const FaultEntry& a, const FaultEntry& b) { return a.at < b.at; });
  std::size_t next_fault = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const double dt = scenario_.time_step;
  const int record_every = std::max(1, static_cast<int>(std::lround(0.1 / dt)));
  double t = 0.0;
  for (std::size_t tick = 0; t < scenario_.duration - 1e-9; ++tick) {
    if (options_.stop_signal != nullptr && options_.stop_signal->load() != 0) {
      summary.stopped_by = options_.stop_signal->load();
      script_log_.push_back("t=" + format_fixed(t, 1) + " stopped by signal " + std::to_string(summary.stopped_by) +
                            ": the run ends here as it would at its end");
      break;
    }
    apply_due_steps(steps, next_step, t);
    strike_due_faults(faults, next_fault, t);
    if (auctions) {
      for (std::string& line : runtime_->tick_tasks(t)) script_log_.push_back(std::move(line));
    }
    simulator_->step();
    t = simulator_->time();
    for (const auto& robot : runtime_->robots()) robot->step(t);
    if (tick % static_cast<std::size_t>(record_every) == 0) record(t);
    ++summary.ticks;
    // Under auction every task has an end: stop once all of them are done.
    if (auctions && all_tasks_done()) {
      record(t);
      break;
    }
  }
  summary.duration = t;
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  summary.lines = script_log_;
  summarize(summary);
  summary.task_progress = task_progress_;
  if (!options_.out.empty()) {
    COMUTAR_RETURN_IF_ERROR(write_run_outputs(options_.out, world_, record_, options_.images, summary.lines));
  }
  return summary;
}

}  // namespace comutar::simhost
