// Discovery at scale (issue #20 item 2): how long until an observer (a dispatcher's participant,
// say) has heard every robot's presence and is matched with each both ways on every auction
// topic, for fleets of N robots started at once as `comutar fleet` processes (K robots each),
// with simple (multicast) discovery and with the Fast DDS Discovery Server
// (`fast-discovery-server`, ROS_DISCOVERY_SERVER), alternately in one run.
// Usage: discovery_bench [--robots 50,100,200] [--per-process 10] [--runs 1] [--domain D] [--port P]
// Prints one line per fleet size and mode: seconds to presence of all, to all matched, and the
// CPU seconds the whole fleet spent in that time.
#include <signal.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "dataplane/data_plane.hpp"
#include "plugin/catalog.hpp"

extern char** environ;

namespace {

using namespace comutar;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Starts `args`, its stdout to `out` (default: nowhere), its stderr nowhere.
pid_t spawn(std::vector<std::string> args, const std::string& out = "/dev/null") {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t quiet;
  posix_spawn_file_actions_init(&quiet);
  posix_spawn_file_actions_addopen(&quiet, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&quiet, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &quiet, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&quiet);
  if (rc != 0) {
    std::fprintf(stderr, "cannot start %s: %s\n", args[0].c_str(), std::strerror(rc));
    std::exit(1);
  }
  return pid;
}

void stop(const std::vector<pid_t>& pids) {
  for (pid_t p : pids) kill(p, SIGTERM);
  for (pid_t p : pids) waitpid(p, nullptr, 0);
}

double children_cpu() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Found {
  double present = -1, matched = -1, cpu = 0;
};

// One fleet of n robots in processes of k, observed from this process (a process per
// measurement: Fast DDS reads ROS_DISCOVERY_SERVER once per process).
Found run(std::size_t n, std::size_t k, int domain, const fs::path& dir, const InformationTypeRegistry& types) {
  std::vector<pid_t> fleets;
  const double cpu0 = children_cpu();
  const auto t0 = Clock::now();
  for (std::size_t p = 0; p * k < n; ++p) {
    const fs::path manifest = dir / ("f" + std::to_string(p) + ".json");
    std::ofstream(manifest) << R"({"id": "f)" << p
                            << R"(", "resources": {"cpu": {"capacity": 1}, "bandwidth": {"capacity": 100}, "position": {}},
  "plugins": ["comutar_localize", "comutar_transport"],
  "actions": [{"name": "localize", "action": "localize"}, {"name": "transport", "action": "transport"}]})";
    const std::size_t copies = std::min(k, n - p * k);
    fleets.push_back(spawn({COMUTAR_EXE, "--step-timeout", "0", "fleet", manifest.string(), "--copies", std::to_string(copies),
                            "--spacing", "0.6", "-d", std::to_string(domain)}));
  }
  DataPlaneOptions o;
  o.domain_id = domain;
  o.participant_name = "observer";
  auto plane = DataPlane::create(o, types);
  if (!plane) {
    std::fprintf(stderr, "%s\n", plane.error().message().c_str());
    std::exit(1);
  }
  Found r;
  const double limit = 120.0;
  while (since(t0) < limit) {
    const auto robots = (*plane)->robots();
    if (r.present < 0 && robots.size() >= n) r.present = since(t0);
    if (r.present >= 0) {
      bool all = true;
      for (const RobotPresence& p : robots) all = all && (*plane)->auction_matched(p.robot_id);
      if (all) {
        r.matched = since(t0);
        break;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (r.present < 0) std::fprintf(stderr, "%zu robots: only %zu present after %.0f s\n", n, (*plane)->robots().size(), limit);
  plane->reset();
  stop(fleets);
  r.cpu = children_cpu() - cpu0;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes{50, 100, 200};
  std::size_t per_process = 10;
  int runs = 1, domain = 85, port = 11911;
  long observe = -1;  // --observe N: one measurement, printed as "present matched cpu"
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--robots")) {
      sizes.clear();
      std::stringstream ss(argv[i + 1]);
      for (std::string tok; std::getline(ss, tok, ',');) sizes.push_back(std::stoul(tok));
    }
    if (!std::strcmp(argv[i], "--per-process")) per_process = std::stoul(argv[i + 1]);
    if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--domain")) domain = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--port")) port = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--observe")) observe = std::atol(argv[i + 1]);
  }
  if (per_process == 0) {
    std::fprintf(stderr, "--per-process must be at least 1\n");
    return 2;
  }
  spdlog::set_level(spdlog::level::err);
  Catalog catalog;
  if (observe > 0) {
    const fs::path here = fs::temp_directory_path() / ("comutar_discovery_bench_" + std::to_string(::getpid()));
    fs::create_directories(here);
    const Found r = run(static_cast<std::size_t>(observe), per_process, domain, here, catalog.types());
    fs::remove_all(here);
    std::printf("%.3f %.3f %.3f\n", r.present, r.matched, r.cpu);
    return 0;
  }
  const fs::path dir = fs::temp_directory_path() / ("comutar_discovery_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::printf("# discovery_bench: fleets of `comutar fleet` processes, %zu robots each, domain %d, %d run(s) each\n",
              per_process, domain, runs);
  std::printf("%7s %10s %10s %12s %12s %10s\n", "robots", "processes", "discovery", "present_s", "matched_s", "cpu_s");
  const std::string server_at = "127.0.0.1:" + std::to_string(port);
  for (std::size_t n : sizes) {
    for (int run_index = 0; run_index < runs; ++run_index) {
      for (const bool server : {false, true}) {
        pid_t server_pid = -1;
        if (server) {
          server_pid = spawn({"fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)});
          std::this_thread::sleep_for(std::chrono::milliseconds(500));
          setenv("ROS_DISCOVERY_SERVER", server_at.c_str(), 1);
        } else {
          unsetenv("ROS_DISCOVERY_SERVER");
        }
        const fs::path out = dir / "observed.txt";
        const pid_t child = spawn({argv[0], "--observe", std::to_string(n), "--per-process", std::to_string(per_process),
                                   "--domain", std::to_string(domain)},
                                  out.string());
        waitpid(child, nullptr, 0);
        Found r;
        std::ifstream(out) >> r.present >> r.matched >> r.cpu;
        if (server_pid > 0) stop({server_pid});
        unsetenv("ROS_DISCOVERY_SERVER");
        std::printf("%7zu %10zu %10s %12.2f %12.2f %10.2f\n", n, (n + per_process - 1) / per_process, server ? "server" : "simple",
                    r.present, r.matched, r.cpu);
        std::fflush(stdout);
        std::this_thread::sleep_for(std::chrono::seconds(2));  // the last fleet's leftovers go
      }
    }
  }
  fs::remove_all(dir);
  return 0;
}
