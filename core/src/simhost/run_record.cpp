#include "simhost/run_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace comutar::simhost {

Status write_run_outputs(const std::filesystem::path& out, const sim::WorldSpec& world, const RunRecord& record,
                         bool images, std::vector<std::string>& lines) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Error(ErrorCode::kInvalidArgument, "cannot create " + out.string() + ": " + ec.message());
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("progress_", 0) == 0 || name.rfind("trajectory_", 0) == 0) fs::remove(entry.path(), ec);
  }
  {
    std::ofstream f(out / "trajectory.csv");
    f << "t,robot,x,y,theta,active,actions\n";
    for (const RunRecord::Row& r : record.rows) {
      f << r.t << "," << r.robot << "," << r.pose.x << "," << r.pose.y << "," << r.pose.theta << "," << r.active << ","
        << r.actions << "\n";
    }
    std::ofstream g(out / "progress.csv");
    g << "t,robot,instance,progress\n";
    for (const RunRecord::ProgressRow& r : record.progress) g << r.t << "," << r.robot << "," << r.instance << "," << r.progress << "\n";
    // gnuplot draws a line through consecutive rows: one file per robot and per task action.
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
    for (const RunRecord::ProgressRow& r : record.progress) {
      std::ofstream(out / ("progress_" + r.robot + "_" + r.instance + ".csv"), std::ios::app)
          << r.t << "," << r.progress << "\n";
    }
    {
      std::ofstream bc(out / "boxes.csv");
      bc << "t,box,x,y,theta\n";
      for (const RunRecord::BoxRow& r : record.boxes) bc << r.t << "," << r.box.id << "," << r.box.x << "," << r.box.y << "," << r.box.theta << "\n";
      // Box outlines, every 5 s and at the end, and each box's path.
      std::ofstream bo(out / "boxes.dat");
      for (std::size_t i = 0; i < record.boxes.size(); ++i) {
        const RunRecord::BoxRow& r = record.boxes[i];
        const bool last_of_box = std::none_of(record.boxes.begin() + static_cast<std::ptrdiff_t>(i) + 1, record.boxes.end(),
                                              [&](const RunRecord::BoxRow& o) { return o.box.id == r.box.id; });
        if (std::fmod(r.t + 1e-6, 5.0) > 0.1 && !last_of_box && i >= world.boxes.size()) continue;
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
    std::ofstream w(out / "world.dat");  // obstacle outlines, one polygon per block
    for (const auto& o : world.obstacles) {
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
  lines.push_back("wrote " + (out / "trajectory.csv").string() + ", progress.csv, world.dat");
  if (!images) return {};
  // One gnuplot script renders the three figures (Fig. 6a/7b, 6b, 9 of the paper).
  const fs::path script = out / "figures.gp";
  {
    std::ofstream gp(script);
    gp << "set datafile separator ','\nset terminal pngcairo size 900,600 noenhanced\n";
    gp << "set output '" << (out / "trajectories.png").string() << "'\n";
    gp << "set title 'Trajectories'\nset size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n";
    gp << "set xrange [" << world.x0 << ":" << world.x1 << "]\nset yrange [" << world.y0 << ":" << world.y1 << "]\n";
    gp << "plot '" << (out / "world.dat").string() << "' using 1:2 with filledcurves "
       << "fc rgb '#999999' notitle";
    if (!record.boxes.empty()) {
      gp << ", '" << (out / "boxes.dat").string() << "' using 1:2 with lines lc rgb '#3060c0' title 'box (every 5 s)'";
    }
    for (const std::string& robot : record.robots) {
      gp << ", '" << (out / ("trajectory_" + robot + ".csv")).string() << "' using 2:3 with lines lw 2 title '" << robot
         << "'";
    }
    gp << "\nset size noratio\nset autoscale\nunset xrange\nunset yrange\n";
    gp << "set output '" << (out / "actions.png").string() << "'\n";
    gp << "set title 'Running actions per robot'\nset xlabel 't (s)'\nset ylabel 'running actions'\n";
    for (double ft : record.faults) {
      gp << "set arrow from " << ft << ", graph 0 to " << ft << ", graph 1 nohead lc rgb 'red' dt 2\n";
      gp << "set label 'fault' at " << ft << ", graph 0.95 offset 0.5,0 tc rgb 'red'\n";
    }
    gp << "plot ";
    bool first = true;
    for (const std::string& robot : record.robots) {
      gp << (first ? "" : ", ") << "'" << (out / ("trajectory_" + robot + ".csv")).string()
         << "' using 1:4 with steps lw 2 title '" << robot << "'";
      first = false;
    }
    gp << "\nunset arrow\nunset label\n";
    if (record.motion) {  // Fig. 8 needs each robot's dynamic window, which only an embedded run sees
      gp << "set output '" << (out / "availability.png").string() << "'\n";
      gp << "set title 'Position resource available in the next control period (share of the dynamic window)'\n";
      gp << "set ylabel 'share of candidates'\nset yrange [0:1.05]\nplot ";
      first = true;
      for (const std::string& robot : record.robots) {
        const std::string f = (out / ("trajectory_" + robot + ".csv")).string();
        gp << (first ? "" : ", ") << "'" << f << "' using 1:5 with lines lw 2 title '" << robot << " admissible', '" << f
           << "' using 1:6 with lines lw 1 dt 2 title '" << robot << " outside the actions'' region', '" << f
           << "' using 1:7 with lines lw 1 dt 3 title '" << robot << " blocked by obstacles'";
        first = false;
      }
    }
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
  lines.push_back(std::string("wrote trajectories.png, actions.png, ") + (record.motion ? "availability.png, " : "") +
                  "progress.png in " + out.string());
  return {};
}

}  // namespace comutar::simhost
