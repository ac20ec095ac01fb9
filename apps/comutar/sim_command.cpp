// `comutar sim` (embedded, or one process per robot) and `comutar sim-server`.
#include "commands.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <csignal>
#include <pthread.h>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>

#include "embedded/embedded_runtime.hpp"
#include "model/format.hpp"
#include "robot/plugin_watch.hpp"
#include "security/identity.hpp"
#include "simhost/sim_run.hpp"
#include "simhost/sim_server.hpp"

namespace comutar::cli {

namespace {

// SIGTERM or SIGINT ends a run across processes as its end does (simhost::SimServerOptions).
std::atomic<int> g_stop_signal{0};
void on_stop_signal(int signal) { g_stop_signal = signal; }
void end_runs_on_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  // A parent that started us with them blocked (a launcher, a test) gets them answered too; one
  // already pending is delivered here, and the run stops at its start.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_UNBLOCK, &stop, nullptr);
}

// What one run leaves for the command: the task progress series for a comparison, and whether
// every auctioned task completed.
struct RunOutcome {
  std::vector<std::pair<double, double>> progress;
  bool completed = true;
};

// Runs one scenario and prints its summary.
Result<RunOutcome> simulate_one(const CommonOptions& common, const DomainOptions& domain,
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
    {  // what the embedded run would refuse at start (a task nobody can take), refused here too
      Catalog catalog;
      PluginLoader loader(catalog);
      loader.trust_manifest_paths(common.trust_plugin_paths);
      add_search_paths(loader, common);
      add_shipped_plugin_path(loader, common);
      COMUTAR_RETURN_IF_ERROR(EmbeddedRuntime::create(sc, loader, catalog).status());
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
    so.trust_plugin_paths = common.trust_plugin_paths;
    so.step_timeout = common.step_timeout;
    so.stop_signal = &g_stop_signal;
    so.transport = domain.transport;
    so.security = domain.security;
    so.restart_after = options.restart_after;
    so.robots_per_process = options.robots_per_process;
    if (options.holder_lease) so.holder_lease = *options.holder_lease;
    so.http_port = options.http_port;
    so.http_host = options.http_host;
    so.http_token = options.http_token;
    end_runs_on_signals();
    COMUTAR_ASSIGN_OR_RETURN(const simhost::SimServerSummary r, simhost::run_sim_server(domain.domain, domain.wait, so));
    std::cout << std::fixed << std::setprecision(1) << r.duration << " s simulated in " << r.wall_seconds
              << " s, " << (options.robots_per_process > 1 ? "up to " + std::to_string(options.robots_per_process) + " robots per process"
                                                                : std::string("one process per robot"))
              << " (" << std::setprecision(2) << r.duration / std::max(r.wall_seconds, 1e-9)
              << "x real time)\n";
    return RunOutcome{r.task_progress, r.all_tasks_completed};
  }
  simhost::SimRunOptions o{scenario, out, options.seed, !options.no_images, &g_stop_signal, common.trust_plugin_paths};
  end_runs_on_signals();
  COMUTAR_ASSIGN_OR_RETURN(auto run, simhost::SimRun::create(o, common.plugin_paths, shipped_plugin_dir(common)));
  COMUTAR_ASSIGN_OR_RETURN(auto summary, run->run());
  for (const auto& line : summary.lines) std::cout << line << "\n";
  std::cout << std::fixed << std::setprecision(1) << summary.duration << " s simulated in " << summary.wall_seconds
            << " s (" << std::setprecision(0) << summary.duration / std::max(summary.wall_seconds, 1e-9)
            << "x real time)\n";
  if (summary.stopped_by != 0) {
    return Error(ErrorCode::kFailedPrecondition,
                 "the run was stopped by signal " + std::to_string(summary.stopped_by) + " at t=" +
                     format_fixed(summary.duration) + (out.empty() ? "" : "; what it recorded is in " + out.string()));
  }
  return RunOutcome{summary.task_progress, summary.all_tasks_completed};
}

}  // namespace

namespace {

using Series = std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>>;

// comparison.csv, one file per run, and (unless no_images) comparison.png: Fig. 9.
Status write_comparison(const std::filesystem::path& out, bool no_images, const Series& series) {
  std::ofstream csv(out / "comparison.csv");
  csv << "run,t,mean_task_progress\n";
  for (const auto& [name, points] : series) {
    std::ofstream one(out / ("comparison_" + name + ".csv"));
    for (const auto& [t, p] : points) {
      csv << name << "," << t << "," << p << "\n";
      one << t << "," << p << "\n";
    }
  }
  std::cout << "wrote " << (out / "comparison.csv").string() << "\n";
  if (no_images) return {};
  const std::filesystem::path script = out / "comparison.gp";
  {
    std::ofstream gp(script);
    gp << "set datafile separator ','\nset terminal pngcairo size 900,600 noenhanced\n";
    gp << "set output '" << (out / "comparison.png").string() << "'\n";
    gp << "set title 'Mean task progress per run'\nset xlabel 't (s)'\nset ylabel 'progress'\nset yrange [0:1.05]\n";
    gp << "set key bottom right\nplot ";
    for (std::size_t i = 0; i < series.size(); ++i) {
      gp << (i ? ", " : "") << "'" << (out / ("comparison_" + series[i].first + ".csv")).string()
         << "' using 1:2 with lines lw 2 title '" << series[i].first << "'";
    }
    gp << "\n";
  }
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    return Error(ErrorCode::kInternal, "gnuplot failed (install gnuplot-nox, or pass --no-images)");
  }
  std::cout << "wrote " << (out / "comparison.png").string() << "\n";
  return {};
}

}  // namespace

// Exit codes: 0 every run ran and every auctioned task completed; 1 a run or its input failed, or
// a task did not complete (the summary says which); 2 the command line was wrong (main.cpp).
int simulate(const CommonOptions& common, const DomainOptions& domain, const SimOptions& options) {
  namespace fs = std::filesystem;
  const bool several = options.scenarios.size() > 1;  // each into its own folder, then one figure
  if (options.restart_after > 0.0 && !options.processes) {
    std::cerr << "error: --restart-after restarts robot processes: it needs --processes (an embedded run has none)\n";
    return 2;
  }
  if (options.http_port >= 0 && !options.processes) {
    std::cerr << "error: --http is the dispatcher's: it needs --processes (an embedded run has no dispatcher)\n";
    return 2;
  }
  if (options.robots_per_process != 1 && !options.processes) {
    std::cerr << "error: --robots-per-process groups robot processes: it needs --processes (an embedded run has none)\n";
    return 2;
  }
  if (options.holder_lease && !options.processes) {
    std::cerr << "error: --holder-lease is the dispatcher's: it needs --processes (an embedded run has one process)\n";
    return 2;
  }
  // $COMUTAR_SECURITY is for what joins a domain; an embedded run joins none.
  const char* env = std::getenv(security::kSecurityEnv);
  if (!domain.security.empty() && !options.processes && (env == nullptr || domain.security != env)) {
    std::cerr << "error: --security is DDS Security for the processes of --processes (an embedded run has no DDS)\n";
    return 2;
  }
  if (!options.processes) PluginWatch::watchdog(common.step_timeout);  // the robots' plugins run here
  Series series;
  std::vector<std::string> unfinished;
  for (const fs::path& scenario : options.scenarios) {
    const std::string name = scenario.stem().string();
    if (several) std::cout << "== " << name << "\n";
    const fs::path out = !several || options.out.empty() ? options.out : options.out / name;
    auto r = simulate_one(common, domain, options, scenario, out);
    if (!r) {
      std::cerr << "error: " << r.error().message() << "\n";
      return 1;
    }
    if (!r->completed) unfinished.push_back(scenario.string());
    series.emplace_back(name, std::move(r->progress));
  }
  if (several && !options.out.empty()) {
    if (Status written = write_comparison(options.out, options.no_images, series); !written.ok()) {
      std::cerr << "error: " << written.message() << "\n";
      return 1;
    }
  }
  for (const std::string& s : unfinished) std::cerr << "error: " << s << ": not every task completed\n";
  return unfinished.empty() ? 0 : 1;
}

int sim_server(const DomainOptions& domain, const SimServerOptions& options) {
  SimServerOptions o = options;
  o.self = std::filesystem::read_symlink("/proc/self/exe");  // an auctioned scenario's dispatcher
  o.stop_signal = &g_stop_signal;
  o.transport = domain.transport;
  o.security = domain.security;
  end_runs_on_signals();
  auto run = simhost::run_sim_server(domain.domain, domain.wait, o);
  if (!run) {
    std::cerr << "error: " << run.error().message() << "\n";
    return 1;
  }
  if (run->all_tasks_completed) return 0;
  std::cerr << "error: " << options.scenario.string() << ": not every task completed\n";
  return 1;
}

}  // namespace comutar::cli
