#include "sim_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "plugin_loader.hpp"

namespace comutar::cli {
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
  auto scenario = load_scenario_manifest(options.scenario);
  if (!scenario.ok()) return Error(ErrorCode::kInvalidArgument, scenario.error_text());
  run->scenario_ = *scenario.value;
  if (run->scenario_.world.empty()) {
    return Error(ErrorCode::kInvalidArgument, options.scenario.string() + ": a simulated scenario needs a \"world\"");
  }
  const auto world_file = options.scenario.parent_path() / run->scenario_.world;
  auto world = sim::load_world(world_file);
  if (!world) return world.error();
  run->world_ = *world;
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
  for (const auto& p : plugin_paths) run->loader_->add_search_path(p);
  if (!shipped_plugins.empty()) run->loader_->add_search_path(shipped_plugins);
  auto runtime = EmbeddedRuntime::create(run->scenario_, *run->loader_, run->catalog_,
                                         [sim = run->simulator_.get()](const RobotPlacement& place) {
                                           return sim->devices(place.robot.id);
                                         });
  if (!runtime) return runtime.error();
  run->runtime_ = std::move(*runtime);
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
      if (!robot->manifest_of(inst)->tasks.empty()) progress_.push_back({t, robot->id(), inst, robot->progress(inst)});
    }
    rows_.push_back({t, robot->id(), p, active, names, robot->last_motion()});
  }
  for (const sim::Obstacle& b : simulator_->boxes()) box_rows_.push_back({t, b});
  const auto& records = runtime_->task_records();
  if (!records.empty()) {
    double sum = 0.0;
    for (const auto& r : records) sum += r.state == EmbeddedRuntime::TaskRecord::State::kCompleted ? 1.0 : r.progress;
    task_progress_.emplace_back(t, sum / static_cast<double>(records.size()));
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
    while (next_step < steps.size() && steps[next_step].at <= t + 1e-9) {
      ScriptStep s = steps[next_step++];
      s.at = t;
      ScriptEvent ev = runtime_->apply(s);
      std::ostringstream line;
      line << "t=" << std::fixed << std::setprecision(1) << t << " " << to_string(s.op) << " " << s.robot << "/" << s.action
           << ": " << (ev.ok ? "ok" : "refused");
      for (const auto& r : ev.admission.refusals) line << " (" << r << ")";
      if (!ev.error.empty()) line << " (" << ev.error << ")";
      script_log_.push_back(line.str());
    }
    while (next_fault < faults.size() && faults[next_fault].at <= t + 1e-9) {
      const FaultEntry& f = faults[next_fault++];
      simulator_->halt_laser(f.robot);
      std::ostringstream line;
      line << "t=" << std::fixed << std::setprecision(1) << t << " fault: " << f.robot << "'s " << f.halt << " halted";
      script_log_.push_back(line.str());
      fault_times_.push_back(t);
    }
    if (auctions) {
      for (std::string& line : runtime_->tick_tasks(t)) script_log_.push_back(std::move(line));
    }
    simulator_->step();
    t = simulator_->time();
    for (const auto& robot : runtime_->robots()) robot->step(t);
    if (tick % static_cast<std::size_t>(record_every) == 0) record(t);
    ++summary.ticks;
    // Under auction every task has an end: stop once all of them are done.
    const auto& records = runtime_->task_records();
    if (auctions && !records.empty() &&
        std::all_of(records.begin(), records.end(), [](const EmbeddedRuntime::TaskRecord& r) {
          return r.state == EmbeddedRuntime::TaskRecord::State::kCompleted;
        })) {
      record(t);
      break;
    }
  }
  summary.duration = t;
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  summary.lines = script_log_;
  for (const auto& robot : runtime_->robots()) {
    const Pose2D p = *simulator_->pose(robot->id());
    std::ostringstream line;
    line << std::fixed << std::setprecision(2) << robot->id() << " at (" << p.x << ", " << p.y << ")";
    for (const auto& inst : robot->instances()) {
      if (!robot->manifest_of(inst)->tasks.empty() && *robot->state(inst) == ActionState::kActive) {
        line << ", " << inst << " " << std::setprecision(0) << 100.0 * robot->progress(inst) << "%" << std::setprecision(2);
      }
    }
    line << ", " << robot->stall_log().size() << " stall(s)";
    const MotionReport& m = robot->last_motion();
    if (!m.stopped_because.empty()) line << ", stopped: " << m.stopped_because;
    summary.lines.push_back(line.str());
  }
  if (auctions) {
    double total = 0.0;
    bool all = true;
    for (const auto& r : runtime_->task_records()) {
      std::ostringstream line;
      line << std::fixed << std::setprecision(1) << "task " << r.spec.id << ": ";
      if (r.completed_at) {
        line << "completed at t=" << *r.completed_at << " by " << r.holder->bidder;
        total = std::max(total, *r.completed_at);
      } else {
        all = false;
        line << "not completed (" << std::setprecision(0) << 100 * r.progress << "% by its current holder)";
      }
      line << ", allocated " << r.allocations << " time(s)";
      if (!r.gave_up.empty()) line << ", given up by " << *r.gave_up.begin();
      summary.lines.push_back(line.str());
    }
    std::ostringstream line;
    line << std::fixed << std::setprecision(1);
    if (all) {
      line << "all tasks completed: total " << total << " s";
    } else {
      line << "not every task completed";
    }
    summary.lines.push_back(line.str());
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
  summary.task_progress = task_progress_;
  if (!options_.out.empty()) COMUTAR_RETURN_IF_ERROR(write_outputs(summary));
  return summary;
}

Status SimRun::write_outputs(SimRunSummary& summary) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(options_.out, ec);
  if (ec) return Error(ErrorCode::kInvalidArgument, "cannot create " + options_.out.string() + ": " + ec.message());
  for (const auto& entry : fs::directory_iterator(options_.out, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("progress_", 0) == 0 || name.rfind("trajectory_", 0) == 0) fs::remove(entry.path(), ec);
  }
  {
    std::ofstream f(options_.out / "trajectory.csv");
    f << "t,robot,x,y,theta,active,actions\n";
    for (const Row& r : rows_) {
      f << r.t << "," << r.robot << "," << r.pose.x << "," << r.pose.y << "," << r.pose.theta << "," << r.active << ","
        << r.actions << "\n";
    }
    std::ofstream g(options_.out / "progress.csv");
    g << "t,robot,instance,progress\n";
    for (const ProgressRow& r : progress_) g << r.t << "," << r.robot << "," << r.instance << "," << r.progress << "\n";
    // gnuplot draws a line through consecutive rows: one file per robot and per task action.
    for (const auto& robot : runtime_->robots()) {
      std::ofstream tr(options_.out / ("trajectory_" + robot->id() + ".csv"));
      for (const Row& r : rows_) {
        if (r.robot != robot->id()) continue;
        const MotionReport& m = r.motion;
        const double n = m.sampled > 0 ? static_cast<double>(m.sampled) : 1.0;
        // Columns 5-8: shares of the dynamic window admissible, outside the region, blocked by
        // obstacles, refused in velocity space (Fig. 8).
        auto share = [&](std::size_t k) { return static_cast<double>(k) / n; };
        tr << r.t << "," << r.pose.x << "," << r.pose.y << "," << r.active << "," << share(m.admissible) << ","
           << share(m.outside) << "," << share(m.blocked) << "," << share(m.refused) << "\n";
      }
    }
    for (const ProgressRow& r : progress_) {
      std::ofstream(options_.out / ("progress_" + r.robot + "_" + r.instance + ".csv"), std::ios::app)
          << r.t << "," << r.progress << "\n";
    }
    {
      std::ofstream bc(options_.out / "boxes.csv");
      bc << "t,box,x,y,theta\n";
      for (const BoxRow& r : box_rows_) bc << r.t << "," << r.box.id << "," << r.box.x << "," << r.box.y << "," << r.box.theta << "\n";
      // Box outlines, every 5 s and at the end, and each box's path.
      std::ofstream bo(options_.out / "boxes.dat");
      for (std::size_t i = 0; i < box_rows_.size(); ++i) {
        const BoxRow& r = box_rows_[i];
        const bool last_of_box = std::none_of(box_rows_.begin() + static_cast<std::ptrdiff_t>(i) + 1, box_rows_.end(),
                                              [&](const BoxRow& o) { return o.box.id == r.box.id; });
        if (std::fmod(r.t + 1e-6, 5.0) > 0.1 && !last_of_box && i >= simulator_->boxes().size()) continue;
        const double c = std::cos(r.box.theta), sn = std::sin(r.box.theta);
        for (int k = 0; k <= 4; ++k) {
          const double sx = (k % 4 == 1 || k % 4 == 2) ? 0.5 : -0.5;
          const double sy = (k % 4 >= 2) ? 0.5 : -0.5;
          bo << r.box.x + c * sx * r.box.length - sn * sy * r.box.width << ","
             << r.box.y + sn * sx * r.box.length + c * sy * r.box.width << "\n";
        }
        bo << "\n\n";
      }
    }
    std::ofstream w(options_.out / "world.dat");  // obstacle outlines, one polygon per block
    for (const auto& o : world_.obstacles) {
      const int n = o.shape == sim::Obstacle::Shape::kCircle ? 32 : 4;
      for (int i = 0; i <= n; ++i) {
        if (o.shape == sim::Obstacle::Shape::kCircle) {
          const double a = 2 * M_PI * i / n;
          w << o.x + o.radius * std::cos(a) << "," << o.y + o.radius * std::sin(a) << "\n";
        } else {
          const double sx = (i % 4 == 1 || i % 4 == 2) ? 0.5 : -0.5;
          const double sy = (i % 4 >= 2) ? 0.5 : -0.5;
          const double c = std::cos(o.theta), s = std::sin(o.theta);
          w << o.x + c * sx * o.length - s * sy * o.width << "," << o.y + s * sx * o.length + c * sy * o.width << "\n";
        }
      }
      w << "\n\n";
    }
  }
  summary.lines.push_back("wrote " + (options_.out / "trajectory.csv").string() + ", progress.csv, world.dat");
  if (!options_.images) return {};
  // One gnuplot script renders the three figures (Fig. 6a/7b, 6b, 9 of the paper).
  const fs::path script = options_.out / "figures.gp";
  {
    std::ofstream gp(script);
    gp << "set datafile separator ','\nset terminal pngcairo size 900,600 noenhanced\n";
    gp << "set output '" << (options_.out / "trajectories.png").string() << "'\n";
    gp << "set title 'Trajectories'\nset size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n";
    gp << "set xrange [" << world_.x0 << ":" << world_.x1 << "]\nset yrange [" << world_.y0 << ":" << world_.y1 << "]\n";
    gp << "plot '" << (options_.out / "world.dat").string() << "' using 1:2 with filledcurves "
       << "fc rgb '#999999' notitle";
    if (!box_rows_.empty()) {
      gp << ", '" << (options_.out / "boxes.dat").string() << "' using 1:2 with lines lc rgb '#3060c0' title 'box (every 5 s)'";
    }
    for (const auto& robot : runtime_->robots()) {
      gp << ", '" << (options_.out / ("trajectory_" + robot->id() + ".csv")).string()
         << "' using 2:3 with lines lw 2 title '" << robot->id() << "'";
    }
    gp << "\nset size noratio\nset autoscale\nunset xrange\nunset yrange\n";
    gp << "set output '" << (options_.out / "actions.png").string() << "'\n";
    gp << "set title 'Running actions per robot'\nset xlabel 't (s)'\nset ylabel 'running actions'\n";
    for (double ft : fault_times_) {
      gp << "set arrow from " << ft << ", graph 0 to " << ft << ", graph 1 nohead lc rgb 'red' dt 2\n";
      gp << "set label 'fault' at " << ft << ", graph 0.95 offset 0.5,0 tc rgb 'red'\n";
    }
    gp << "plot ";
    bool first = true;
    for (const auto& robot : runtime_->robots()) {
      gp << (first ? "" : ", ") << "'" << (options_.out / ("trajectory_" + robot->id() + ".csv")).string()
         << "' using 1:4 with steps lw 2 title '" << robot->id() << "'";
      first = false;
    }
    gp << "\nunset arrow\nunset label\nset output '" << (options_.out / "availability.png").string() << "'\n";
    gp << "set title 'Position resource available in the next control period (share of the dynamic window)'\n";
    gp << "set ylabel 'share of candidates'\nset yrange [0:1.05]\nplot ";
    first = true;
    for (const auto& robot : runtime_->robots()) {
      const std::string f = (options_.out / ("trajectory_" + robot->id() + ".csv")).string();
      gp << (first ? "" : ", ") << "'" << f << "' using 1:5 with lines lw 2 title '" << robot->id() << " admissible', '" << f
         << "' using 1:6 with lines lw 1 dt 2 title '" << robot->id() << " outside the actions'' region', '" << f
         << "' using 1:7 with lines lw 1 dt 3 title '" << robot->id() << " blocked by obstacles'";
      first = false;
    }
    gp << "\nunset yrange\nset output '" << (options_.out / "progress.png").string() << "'\n";
    gp << "set title 'Task progress'\nset ylabel 'progress'\nset yrange [0:1.05]\nplot ";
    std::vector<std::pair<std::string, std::string>> series;
    for (const ProgressRow& r : progress_) {
      if (std::find(series.begin(), series.end(), std::make_pair(r.robot, r.instance)) == series.end()) {
        series.emplace_back(r.robot, r.instance);
      }
    }
    if (series.empty()) gp << "NaN notitle";
    for (std::size_t i = 0; i < series.size(); ++i) {
      gp << (i ? ", " : "") << "'"
         << (options_.out / ("progress_" + series[i].first + "_" + series[i].second + ".csv")).string()
         << "' using 1:2 with lines lw 2 title '" << series[i].first << "/" << series[i].second << "'";
    }
    gp << "\n";
  }
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return Error(ErrorCode::kInternal, "cannot run gnuplot");
  std::string output;
  char buf[512];
  while (fgets(buf, sizeof buf, p) != nullptr) output += buf;
  const int status = pclose(p);
  if (status != 0) {
    return Error(ErrorCode::kInternal, "gnuplot failed (install gnuplot-nox, or pass --no-images): " + output);
  }
  summary.lines.push_back("wrote trajectories.png, actions.png, availability.png, progress.png in " + options_.out.string());
  return {};
}

}  // namespace comutar::cli
