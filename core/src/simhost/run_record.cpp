#include "simhost/run_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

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
  f << "t,robot,x,y,theta,active,actions\n";
  for (const RunRecord::Row& r : record.rows) {
    f << r.t << "," << r.robot << "," << r.pose.x << "," << r.pose.y << "," << r.pose.theta << "," << r.active << ","
      << r.actions << "\n";
  }
  for (const std::string& robot : record.robots) {
    std::ofstream tr(out / ("trajectory_" + robot + ".csv"));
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
  g << "t,robot,instance,progress\n";
  for (const RunRecord::ProgressRow& r : record.progress) g << r.t << "," << r.robot << "," << r.instance << "," << r.progress << "\n";
  for (const RunRecord::ProgressRow& r : record.progress) {
    std::ofstream(out / ("progress_" + r.robot + "_" + r.instance + ".csv"), std::ios::app)
        << r.t << "," << r.progress << "\n";
  }
}

// boxes.csv, and box outlines every 5 s and at the end (boxes.dat).
void write_boxes(const fs::path& out, const sim::WorldSpec& world, const RunRecord& record) {
  std::ofstream bc(out / "boxes.csv");
  bc << "t,box,x,y,theta\n";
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

std::string robot_file(const fs::path& out, const std::string& robot) {
  return (out / ("trajectory_" + robot + ".csv")).string();
}

void plot_trajectories(std::ostream& gp, const fs::path& out, const sim::WorldSpec& world, const RunRecord& record) {
  gp << "set output '" << (out / "trajectories.png").string() << "'\n";
  gp << "set title 'Trajectories'\nset size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n";
  gp << "set xrange [" << world.x0 << ":" << world.x1 << "]\nset yrange [" << world.y0 << ":" << world.y1 << "]\n";
  gp << "plot '" << (out / "world.dat").string() << "' using 1:2 with filledcurves "
     << "fc rgb '#999999' notitle";
  if (!record.boxes.empty()) {
    gp << ", '" << (out / "boxes.dat").string() << "' using 1:2 with lines lc rgb '#3060c0' title 'box (every 5 s)'";
  }
  for (const std::string& robot : record.robots) {
    gp << ", '" << robot_file(out, robot) << "' using 2:3 with lines lw 2 title '" << robot << "'";
  }
  gp << "\nset size noratio\nset autoscale\nunset xrange\nunset yrange\n";
}

void plot_actions(std::ostream& gp, const fs::path& out, const RunRecord& record) {
  gp << "set output '" << (out / "actions.png").string() << "'\n";
  gp << "set title 'Running actions per robot'\nset xlabel 't (s)'\nset ylabel 'running actions'\n";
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
  gp << "\nunset arrow\nunset label\n";
}

// Fig. 8 needs each robot's dynamic window, which only a run whose robots report it has.
void plot_availability(std::ostream& gp, const fs::path& out, const RunRecord& record) {
  if (!record.motion) return;
  gp << "set output '" << (out / "availability.png").string() << "'\n";
  gp << "set title 'Position resource available in the next control period (share of the dynamic window)'\n";
  gp << "set ylabel 'share of candidates'\nset yrange [0:1.05]\nplot ";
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
  gp << "\nunset yrange\nset output '" << (out / "progress.png").string() << "'\n";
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
