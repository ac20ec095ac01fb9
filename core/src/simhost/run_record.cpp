#include "simhost/run_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "model/format.hpp"

namespace comutar::simhost {

namespace {

namespace fs = std::filesystem;

// A box's corners (closed: the first again at the end), for gnuplot's outlines.
template <class Emit>
void box_outline(double x, double y, double theta, double length, double width, Emit&& emit) {
  const double c = std::cos(theta), s = std::sin(theta);
  for (int k = 0; k <= 4; ++k) {
    const double sx = (k % 4 == 1 || k % 4 == 2) ? 0.5 : -0.5;
    const double sy = (k % 4 >= 2) ? 0.5 : -0.5;
    emit(x + c * sx * length - s * sy * width, y + s * sx * length + c * sy * width);
  }
}

// The folder, without the per-robot and per-task files of an earlier run.
Status prepare(const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Error(ErrorCode::kInvalidArgument, "cannot create " + out.string() + ": " + ec.message());
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("progress_", 0) == 0 || name.rfind("trajectory_", 0) == 0) fs::remove(entry.path(), ec);
  }
  return {};
}

// trajectory.csv, and one file per robot: gnuplot draws a line through consecutive rows.
void write_trajectories(const fs::path& out, const RunRecord& record) {
  std::ofstream f(out / "trajectory.csv");
  f << "t_s,robot,x_m,y_m,theta_rad,active,actions\n";
  for (const RunRecord::Row& r : record.rows) {
    f << r.t << "," << r.robot << "," << r.pose.x << "," << r.pose.y << "," << r.pose.theta << "," << r.active << ","
      << r.actions << "\n";
  }
  for (const std::string& robot : record.robots) {
    std::ofstream tr(out / ("trajectory_" + robot + ".csv"));
    // gnuplot skips the header: its columns are read by number.
    tr << "# t_s,x_m,y_m,active,admissible_share,outside_share,blocked_share,refused_share\n";
    for (const RunRecord::Row& r : record.rows) {
      if (r.robot != robot) continue;
      const MotionReport& m = r.motion;
      const double n = m.sampled > 0 ? static_cast<double>(m.sampled) : 1.0;
      // Columns 5-8: shares of the dynamic window admissible, outside the region, blocked by
      // obstacles, refused in velocity space (Fig. 8).
      auto share = [&](std::size_t k) { return static_cast<double>(k) / n; };
      tr << r.t << "," << r.pose.x << "," << r.pose.y << "," << r.active << "," << share(m.admissible) << ","
         << share(m.outside) << "," << share(m.blocked) << "," << share(m.refused) << "\n";
    }
  }
}

// progress.csv, and one file per robot and task action.
void write_progress(const fs::path& out, const RunRecord& record) {
  std::ofstream g(out / "progress.csv");
  g << "t_s,robot,instance,progress_share\n";
  for (const RunRecord::ProgressRow& r : record.progress) g << r.t << "," << r.robot << "," << r.instance << "," << r.progress << "\n";
  std::set<std::string> started;
  for (const RunRecord::ProgressRow& r : record.progress) {
    const fs::path file = out / ("progress_" + r.robot + "_" + r.instance + ".csv");
    const bool first = started.insert(file.string()).second;  // written anew, then appended to
    std::ofstream one(file, first ? std::ios::out | std::ios::trunc : std::ios::out | std::ios::app);
    if (first) one << "# t_s,progress_share\n";
    one << r.t << "," << r.progress << "\n";
  }
}

// boxes.csv, and box outlines every 5 s and at the end (boxes.dat).
void write_boxes(const fs::path& out, const sim::WorldSpec& world, const RunRecord& record) {
  std::ofstream bc(out / "boxes.csv");
  bc << "t_s,box,x_m,y_m,theta_rad\n";
  for (const RunRecord::BoxRow& r : record.boxes) bc << r.t << "," << r.box.id << "," << r.box.x << "," << r.box.y << "," << r.box.theta << "\n";
  std::ofstream bo(out / "boxes.dat");
  for (std::size_t i = 0; i < record.boxes.size(); ++i) {
    const RunRecord::BoxRow& r = record.boxes[i];
    const bool last_of_box = std::none_of(record.boxes.begin() + static_cast<std::ptrdiff_t>(i) + 1, record.boxes.end(),
                                          [&](const RunRecord::BoxRow& o) { return o.box.id == r.box.id; });
    if (std::fmod(r.t + 1e-6, 5.0) > 0.1 && !last_of_box && i >= world.boxes.size()) continue;
    box_outline(r.box.x, r.box.y, r.box.theta, r.box.length, r.box.width,
                [&](double x, double y) { bo << x << "," << y << "\n"; });
    bo << "\n\n";
  }
}

// Obstacle outlines, one polygon per block (world.dat).
void write_world(const fs::path& out, const sim::WorldSpec& world) {
  std::ofstream w(out / "world.dat");
  for (const auto& o : world.obstacles) {
    if (o.shape == sim::Obstacle::Shape::kCircle) {
      const int n = 32;
      for (int i = 0; i <= n; ++i) {
        const double a = 2 * M_PI * i / n;
        w << o.x + o.radius * std::cos(a) << "," << o.y + o.radius * std::sin(a) << "\n";
      }
    } else {
      box_outline(o.x, o.y, o.theta, o.length, o.width, [&](double x, double y) { w << x << "," << y << "\n"; });
    }
    w << "\n\n";
  }
}

// starts.dat (each robot's first pose) and marks.dat (task points): x,y,label.
void write_marks(const fs::path& out, const RunRecord& record) {
  std::ofstream s(out / "starts.dat");
  for (const std::string& robot : record.robots) {
    auto first = std::find_if(record.rows.begin(), record.rows.end(), [&](const RunRecord::Row& r) { return r.robot == robot; });
    if (first != record.rows.end()) s << first->pose.x << "," << first->pose.y << "," << robot << "\n";
  }
  std::ofstream m(out / "marks.dat");
  for (const RunRecord::Mark& k : record.marks) m << k.x << "," << k.y << "," << k.label << "\n";
}

std::string robot_file(const fs::path& out, const std::string& robot) {
  return (out / ("trajectory_" + robot + ".csv")).string();
}

void plot_trajectories(std::ostream& gp, const fs::path& out, const sim::WorldSpec& world, const RunRecord& record) {
  gp << "set output '" << (out / "trajectories.png").string() << "'\n";
  gp << "set title 'Trajectories'\nset size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n";
  gp << "set xrange [" << world.x0 << ":" << world.x1 << "]\nset yrange [" << world.y0 << ":" << world.y1 << "]\n";
  int n = 0;
  for (const RunRecord::Area& a : record.areas) {  // task areas: dashed outlines, labelled
    gp << "set object " << ++n << " rect from " << a.x0 << "," << a.y0 << " to " << a.x1 << "," << a.y1
       << " fs empty border lc rgb '#c08000' dt 2 lw 1.5\n";
    gp << "set label " << n << " '" << a.label << "' at " << a.x0 << "," << a.y1 << " offset 0.3,-0.8 tc rgb '#c08000'\n";
  }
  gp << "plot '" << (out / "world.dat").string() << "' using 1:2 with filledcurves "
     << "fc rgb '#999999' notitle";
  gp << ", '" << (out / "starts.dat").string() << "' using 1:2:3 with labels point pt 4 ps 1.5 lc rgb 'black' "
     << "offset 1,-1 title 'start'";
  if (!record.marks.empty()) {
    gp << ", '" << (out / "marks.dat").string() << "' using 1:2:3 with labels point pt 7 ps 1.2 lc rgb '#c08000' "
       << "offset 1,1 title 'task goals'";
  }
  if (!record.boxes.empty()) {
    gp << ", '" << (out / "boxes.dat").string() << "' using 1:2 with lines lc rgb '#3060c0' title 'box (every 5 s)'";
  }
  for (const std::string& robot : record.robots) {
    gp << ", '" << robot_file(out, robot) << "' using 2:3 with lines lw 2 title '" << robot << "'";
  }
  gp << "\nset size noratio\nset autoscale\nunset xrange\nunset yrange\nunset object\nunset label\n";
}

void plot_actions(std::ostream& gp, const fs::path& out, const RunRecord& record) {
  gp << "set output '" << (out / "actions.png").string() << "'\n";
  gp << "set title 'Running actions per robot'\nset xlabel 't (s)'\nset ylabel 'running actions'\n";
  // A count: whole-number ticks, from 0, a little headroom, and robots' steps apart by a hair.
  gp << "set ytics 1\nset format y '%.0f'\nset yrange [-0.2:*]\nset offsets 0, 0, 0.5, 0\nset key outside right\n";
  for (double ft : record.faults) {
    gp << "set arrow from " << ft << ", graph 0 to " << ft << ", graph 1 nohead lc rgb 'red' dt 2\n";
    gp << "set label 'fault' at " << ft << ", graph 0.95 offset 0.5,0 tc rgb 'red'\n";
  }
  gp << "plot ";
  bool first = true;
  for (const std::string& robot : record.robots) {
    gp << (first ? "" : ", ") << "'" << robot_file(out, robot) << "' using 1:4 with steps lw 2 title '" << robot << "'";
    first = false;
  }
  gp << "\nunset arrow\nunset label\nset ytics autofreq\nset format y '%g'\nunset yrange\nset offsets 0, 0, 0, 0\n";
  gp << "set key default\n";
}

// Fig. 8 needs each robot's dynamic window, which only a run whose robots report it has.
void plot_availability(std::ostream& gp, const fs::path& out, const RunRecord& record) {
  if (!record.motion) return;
  gp << "set output '" << (out / "availability.png").string() << "'\n";
  gp << "set title 'Position resource available in the next control period (share of the dynamic window)'\n";
  gp << "set ylabel 'share of candidates'\nset yrange [0:1.05]\nset key outside below\nplot ";
  bool first = true;
  for (const std::string& robot : record.robots) {
    const std::string f = robot_file(out, robot);
    gp << (first ? "" : ", ") << "'" << f << "' using 1:5 with lines lw 2 title '" << robot << " admissible', '" << f
       << "' using 1:6 with lines lw 1 dt 2 title '" << robot << " outside the actions'' region', '" << f
       << "' using 1:7 with lines lw 1 dt 3 title '" << robot << " blocked by obstacles'";
    first = false;
  }
}

void plot_progress(std::ostream& gp, const fs::path& out, const RunRecord& record) {
  gp << "\nset key default\nunset yrange\nset output '" << (out / "progress.png").string() << "'\n";
  gp << "set title 'Task progress'\nset ylabel 'progress'\nset yrange [0:1.05]\nplot ";
  std::vector<std::pair<std::string, std::string>> series;
  for (const RunRecord::ProgressRow& r : record.progress) {
    if (std::find(series.begin(), series.end(), std::make_pair(r.robot, r.instance)) == series.end()) {
      series.emplace_back(r.robot, r.instance);
    }
  }
  if (series.empty()) gp << "NaN notitle";
  for (std::size_t i = 0; i < series.size(); ++i) {
    gp << (i ? ", " : "") << "'"
       << (out / ("progress_" + series[i].first + "_" + series[i].second + ".csv")).string()
       << "' using 1:2 with lines lw 2 title '" << series[i].first << "/" << series[i].second << "'";
  }
  gp << "\n";
}

Status run_gnuplot(const fs::path& script) {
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
  return {};
}

}  // namespace

namespace {

std::optional<double> number_in(const std::map<std::string, ParamValue, std::less<>>& params, const char* name) {
  auto it = params.find(name);
  if (it == params.end()) return std::nullopt;
  if (const double* d = std::get_if<double>(&it->second)) return *d;
  if (const std::int64_t* i = std::get_if<std::int64_t>(&it->second)) return static_cast<double>(*i);
  return std::nullopt;
}

}  // namespace

void mark_tasks(const ScenarioManifest& scenario, RunRecord& record) {
  for (const TaskEntry& task : scenario.tasks) {
    std::map<std::string, ParamValue, std::less<>> params;
    std::string action = task.kind;  // "push-box" is done by "push_box"
    std::replace(action.begin(), action.end(), '-', '_');
    for (const RobotPlacement& place : scenario.robots) {
      for (const ActionInstanceSpec& inst : place.robot.actions) {
        if (inst.action == action && params.empty()) params = inst.params;
      }
    }
    for (const auto& [k, v] : task.params) params[k] = v;
    auto point = [&](const char* x, const char* y, const std::string& what) {
      auto px = number_in(params, x), py = number_in(params, y);
      if (px && py) record.marks.push_back({task.id + " " + what, *px, *py});
    };
    point("producer_x", "producer_y", "pick");
    point("consumer_x", "consumer_y", "drop");
    point("goal_x", "goal_y", "goal");
    auto x0 = number_in(params, "x0"), x1 = number_in(params, "x1"), y0 = number_in(params, "y0"),
         y1 = number_in(params, "y1");
    if (x0 && x1 && y0 && y1) record.areas.push_back({task.id, *x0, *x1, *y0, *y1});
  }
}

std::string motion_summary(std::size_t stalls, const std::string& stopped, double still_for,
                           const std::string& still_because) {
  std::string line = ", " + std::to_string(stalls) + " stall(s)";
  if (!stopped.empty()) line += ", stopped: " + stopped;
  if (still_for + 1e-9 >= MotionSettings{}.report_still_after) {
    line += ", has not moved for " + format_fixed(still_for) + " s (" + still_because + ")";
  }
  return line;
}

Status write_run_outputs(const std::filesystem::path& out, const sim::WorldSpec& world, const RunRecord& record,
                         bool images, std::vector<std::string>& lines) {
  COMUTAR_RETURN_IF_ERROR(prepare(out));
  write_trajectories(out, record);
  write_progress(out, record);
  write_boxes(out, world, record);
  write_world(out, world);
  write_marks(out, record);
  lines.push_back("wrote " + (out / "trajectory.csv").string() + ", progress.csv, world.dat");
  if (!images) return {};
  // One gnuplot script renders the figures (Fig. 6a/7b, 6b, 8, 9 of the paper).
  const fs::path script = out / "figures.gp";
  {
    std::ofstream gp(script);
    gp << "set datafile separator ','\nset terminal pngcairo size 900,600 noenhanced\n";
    plot_trajectories(gp, out, world, record);
    plot_actions(gp, out, record);
    plot_availability(gp, out, record);
    plot_progress(gp, out, record);
  }
  COMUTAR_RETURN_IF_ERROR(run_gnuplot(script));
  lines.push_back(std::string("wrote trajectories.png, actions.png, ") + (record.motion ? "availability.png, " : "") +
                  "progress.png in " + out.string());
  return {};
}

}  // namespace comutar::simhost
