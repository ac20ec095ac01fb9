// `comutar sim` (embedded, or one process per robot) and `comutar sim-server`.
#include "commands.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>

#include "simhost/sim_run.hpp"
#include "simhost/sim_server.hpp"

namespace comutar::cli {

namespace {

// Runs one scenario and prints its summary; the task progress series for a comparison.
Result<std::vector<std::pair<double, double>>> simulate_one(const CommonOptions& common, const DomainOptions& domain,
                                                            const SimOptions& options,
                                                            const std::filesystem::path& scenario,
                                                            const std::filesystem::path& out) {
  if (options.processes) {
    COMUTAR_ASSIGN_OR_RETURN(const ScenarioManifest sc, load_scenario_manifest(scenario).result());
    if (sc.allocation != "auction") {
      return Error(ErrorCode::kInvalidArgument,
                   scenario.string() + ": --processes runs scenarios whose tasks are auctioned (\"allocation\": "
                                       "\"auction\"); a scripted scenario runs embedded only");
    }
    simhost::SimServerOptions so;
    so.scenario = scenario;
    so.speed = options.speed;
    so.seed = options.seed;
    so.out = out;
    so.images = !options.no_images;
    so.spawn_robots = true;
    so.self = std::filesystem::read_symlink("/proc/self/exe");
    so.plugin_paths = common.plugin_paths;
    COMUTAR_ASSIGN_OR_RETURN(const simhost::SimServerSummary r, simhost::run_sim_server(domain.domain, domain.wait, so));
    std::cout << std::fixed << std::setprecision(1) << r.duration << " s simulated in " << r.wall_seconds
              << " s, one process per robot (" << std::setprecision(2) << r.duration / std::max(r.wall_seconds, 1e-9)
              << "x real time)\n";
    return r.task_progress;
  }
  simhost::SimRunOptions o{scenario, out, options.seed, !options.no_images};
  COMUTAR_ASSIGN_OR_RETURN(auto run, simhost::SimRun::create(o, common.plugin_paths, shipped_plugin_dir(common)));
  COMUTAR_ASSIGN_OR_RETURN(auto summary, run->run());
  for (const auto& line : summary.lines) std::cout << line << "\n";
  std::cout << std::fixed << std::setprecision(1) << summary.duration << " s simulated in " << summary.wall_seconds
            << " s (" << std::setprecision(0) << summary.duration / std::max(summary.wall_seconds, 1e-9)
            << "x real time)\n";
  return summary.task_progress;
}

}  // namespace

int simulate(const CommonOptions& common, const DomainOptions& domain, const SimOptions& options) {
  namespace fs = std::filesystem;
  if (options.scenarios.size() == 1) {
    auto r = simulate_one(common, domain, options, options.scenarios.front(), options.out);
    if (!r) {
      std::cerr << "error: " << r.error().message() << "\n";
      return 1;
    }
    return 0;
  }
  // Several runs side by side (Fig. 9): each into its own folder, then one figure.
  std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> series;
  for (const fs::path& scenario : options.scenarios) {
    const std::string name = scenario.stem().string();
    std::cout << "== " << name << "\n";
    auto r = simulate_one(common, domain, options, scenario, options.out.empty() ? fs::path() : options.out / name);
    if (!r) {
      std::cerr << "error: " << r.error().message() << "\n";
      return 1;
    }
    series.emplace_back(name, std::move(*r));
  }
  if (options.out.empty()) return 0;
  std::ofstream csv(options.out / "comparison.csv");
  csv << "run,t,mean_task_progress\n";
  for (const auto& [name, points] : series) {
    std::ofstream one(options.out / ("comparison_" + name + ".csv"));
    for (const auto& [t, p] : points) {
      csv << name << "," << t << "," << p << "\n";
      one << t << "," << p << "\n";
    }
  }
  std::cout << "wrote " << (options.out / "comparison.csv").string() << "\n";
  if (options.no_images) return 0;
  const fs::path script = options.out / "comparison.gp";
  {
    std::ofstream gp(script);
    gp << "set datafile separator ','\nset terminal pngcairo size 900,600 noenhanced\n";
    gp << "set output '" << (options.out / "comparison.png").string() << "'\n";
    gp << "set title 'Mean task progress per run'\nset xlabel 't (s)'\nset ylabel 'progress'\nset yrange [0:1.05]\n";
    gp << "set key bottom right\nplot ";
    for (std::size_t i = 0; i < series.size(); ++i) {
      gp << (i ? ", " : "") << "'" << (options.out / ("comparison_" + series[i].first + ".csv")).string()
         << "' using 1:2 with lines lw 2 title '" << series[i].first << "'";
    }
    gp << "\n";
  }
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "error: gnuplot failed (install gnuplot-nox, or pass --no-images)\n";
    return 1;
  }
  std::cout << "wrote " << (options.out / "comparison.png").string() << "\n";
  return 0;
}

int sim_server(const DomainOptions& domain, const SimServerOptions& options) {
  auto run = simhost::run_sim_server(domain.domain, domain.wait, options);
  if (run) return 0;
  std::cerr << "error: " << run.error().message() << "\n";
  return 1;
}

}  // namespace comutar::cli
