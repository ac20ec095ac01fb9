// The auction over DDS: N robots (localize + transport, the real plugins), each a RobotNode with
// its own DDS participant, and an auctioneer on another participant; random single-robot
// transport tasks as in auction_bench. Robots run in this process (--mode threads, one
// participant each) or one process per robot (--mode processes: this binary re-executed with
// --child). Prints, per fleet size:
//   - award latency (announcement to award, the winner's "started" included) p50 and p99, one
//     auction at a time;
//   - tasks per second when all N tasks are announced at once (concurrent auctions; a task that
//     found every robot busy evaluating others is announced again, as a runner does);
//   - DDS samples per auction (announcement, answers, coalition requests, award, confirmations);
//   - quality: total cost against the optimal assignment on the same costs;
//   - the in-process baseline (InProcessMarket) on the same instance, measured in the same run.
// Usage: auction_dds_bench [--robots 2,10,50] [--instances K] [--mode threads|processes|fleet]
//                          [--per-fleet K] [--domain D] [--seed S] [--independent 0|1] [--independent-upto N]
//                          [--security off|on|both]
// --mode fleet hosts the robots in fleet processes (K robots each, default all in one), one
// DDS participant each, as `comutar fleet` does (issue #20).
// --security on runs every participant under DDS Security (identities issued by
// security::init_security into a temporary folder: a robot certificate each, a dispatcher's for
// the auctioneer); both measures each fleet size without and with it, alternately, in one run.
// A/B switches, read by every process of the bench (its children inherit them):
// COMUTAR_BENCH_NO_ALTERNATIVES=1 robots refuse instead of quoting alternatives in single-task
// rounds gathered together (DdsMarketOptions::alternatives); COMUTAR_BENCH_UNFILTERED_HOST=1 a
// fleet process's participant reads every addressed message (DataPlaneOptions::hosting off).
// --independent 0 skips the N independent auctions at once (with 50 processes on 2 cores their
// rounds outlast their windows and nothing is allocated); the joint round still runs.
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "allocation/auction.hpp"
#include "auction_instances.hpp"
#include "distributed/dds_market.hpp"
#include "plugin/plugin_loader.hpp"
#include "distributed/robot_node.hpp"
#include "security/pki.hpp"

extern char** environ;

namespace {

using namespace comutar;
using namespace comutar::bench;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU seconds (user and system) of this process and of its children that were waited for.
double cpu_seconds() {
  double total = 0.0;
  for (int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    getrusage(who, &u);
    total += static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return total;
}

RobotManifest manifest_of(std::size_t i) {
  char json[512];
  std::snprintf(json, sizeof json, kRobot, ("r" + std::to_string(i)).c_str());
  return *parse_robot_manifest(json).value;
}

// One robot on the domain: composed, localized at its pose, stepping until told to stop.
struct Node {
  std::unique_ptr<FixedOdometry> odometry;
  std::unique_ptr<RobotNode> node;
};

std::unique_ptr<Node> make_node(const Catalog& catalog, std::size_t i, Pose2D at, int domain, const std::string& security,
                                DataPlane* host = nullptr) {
  auto n = std::make_unique<Node>();
  n->odometry = std::make_unique<FixedOdometry>(at);
  RobotNodeOptions o;
  o.dds.domain_id = domain;
  o.host = host;
  if (!security.empty()) o.dds.security = security + "/r" + std::to_string(i);
  o.market.bid_window = 2.0;
  o.market.alternatives = std::getenv("COMUTAR_BENCH_NO_ALTERNATIVES") == nullptr;  // A/B
  auto node = RobotNode::create(manifest_of(i), catalog, Devices{nullptr, n->odometry.get(), nullptr}, o, {});
  if (!node) {
    std::fprintf(stderr, "cannot start robot %zu: %s\n", i, node.error().message().c_str());
    std::exit(1);
  }
  n->node = std::move(*node);
  (void)n->node->activate("localize", 0.0);
  n->node->step(0.05);  // a pose estimate, so that bids know where the robot is
  return n;
}

// A robot process (--child i --pose x y), or a fleet process (--child i --poses x,y,...):
// robots i, i+1, ... hosted on one participant (DataPlane::host, as `comutar fleet` does).
int run_child(const Catalog& catalog, std::size_t i, const std::vector<Pose2D>& at, int domain, const std::string& security,
              bool fleet) {
  spdlog::set_level(spdlog::level::err);  // the parent's stdout carries the figures
  std::unique_ptr<DataPlane> host;
  if (fleet) {
    DataPlaneOptions o;
    o.domain_id = domain;
    o.participant_name = "fleet_" + std::to_string(i);
    o.hosting = std::getenv("COMUTAR_BENCH_UNFILTERED_HOST") == nullptr;  // A/B: the filter for the hosted set
    auto p = DataPlane::create(o, catalog.types());
    if (!p) {
      std::fprintf(stderr, "cannot start fleet %zu: %s\n", i, p.error().message().c_str());
      return 1;
    }
    host = std::move(*p);
  }
  std::vector<std::unique_ptr<Node>> nodes;
  for (std::size_t k = 0; k < at.size(); ++k) nodes.push_back(make_node(catalog, i + k, at[k], domain, security, host.get()));
  static std::atomic<bool> stop{false};
  signal(SIGTERM, [](int) { stop = true; });
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  nodes.clear();  // before their host
  return 0;
}

void end_children(const std::vector<pid_t>& children) {
  for (pid_t pid : children) kill(pid, SIGTERM);
  for (pid_t pid : children) waitpid(pid, nullptr, 0);
}

// Resident memory of a process, MB (0 when it cannot be read).
double rss_mb(pid_t pid) {
  FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/status").c_str(), "r");
  if (f == nullptr) return 0.0;
  char line[256];
  double kb = 0.0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, "VmRSS:", 6) == 0) kb = std::atof(line + 6);
  }
  std::fclose(f);
  return kb / 1024.0;
}

struct Figures {
  std::vector<double> latencies_ms;
  double messages = 0.0;
  std::size_t auctions = 0;
  std::vector<double> ratios;
  std::vector<double> throughput;  // tasks/s, all announced at once
  std::vector<double> joint;       // tasks/s, all in one joint round (again for those left)
  std::vector<double> joint_ratios;
  std::size_t joint_rounds = 0;
  std::size_t joint_tasks = 0;
  double messages_joint = 0.0;
  std::vector<double> baseline_us;
};

// All at once: one thread per task, each announcing until its task is allocated.
void run_independent(Auctioneer& auctioneer, const std::vector<Pose2D>& producers, const std::vector<Pose2D>& consumers,
                     Figures& f) {
  const std::size_t n = producers.size();
  std::atomic<std::size_t> allocated{0};
  const auto t0 = Clock::now();
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < n; ++t) {
    threads.emplace_back([&, t] {
      for (int attempt = 0; attempt < 50; ++attempt) {
        auto out = auctioneer.run(transport_task("c" + std::to_string(t), producers[t], consumers[t]), 0.3);
        if (out && out->winner) {
          ++allocated;
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  }
  for (auto& th : threads) th.join();
  const double wall = since(t0);
  if (allocated != n) std::fprintf(stderr, "concurrent: %zu of %zu tasks allocated\n", allocated.load(), n);
  f.throughput.push_back(static_cast<double>(allocated) / wall);
  for (std::size_t t = 0; t < n; ++t) auctioneer.release("c" + std::to_string(t), 0.4);
  std::this_thread::sleep_for(std::chrono::milliseconds(300 + 10 * n));
}

// Runs every auction of one instance on `market`: one at a time, then all at once as
// independent auctions, then all in one joint round.
void measure(Market& market, const std::vector<Pose2D>& producers, const std::vector<Pose2D>& consumers,
             const std::vector<std::vector<double>>& cost, Figures& f, bool independent) {
  const std::size_t n = producers.size();
  Auctioneer auctioneer(market);
  double total = 0.0;
  for (std::size_t t = 0; t < n; ++t) {
    const auto t0 = Clock::now();
    auto out = auctioneer.run(transport_task("s" + std::to_string(t), producers[t], consumers[t]), 0.1);
    const double ms = since(t0) * 1e3;
    if (!out || !out->winner) {
      std::fprintf(stderr, "task s%zu was not allocated%s\n", t, out ? "" : (": " + out.error().message()).c_str());
      if (out) {
        for (const auto& r : out->refusals) std::fprintf(stderr, "  %s\n", r.c_str());
      }
      std::exit(1);
    }
    f.latencies_ms.push_back(ms);
    f.messages += static_cast<double>(out->messages);
    ++f.auctions;
    total += out->winner->cost;
  }
  f.ratios.push_back(total / optimal(cost));
  std::printf("# %zu robots: one auction at a time: p50 %.2f ms, p99 %.2f ms so far\n", n, percentile(f.latencies_ms, 0.5),
              percentile(f.latencies_ms, 0.99));
  std::fflush(stdout);
  for (std::size_t t = 0; t < n; ++t) auctioneer.release("s" + std::to_string(t), 0.2);
  std::this_thread::sleep_for(std::chrono::milliseconds(300 + 10 * n));  // every robot has released

  if (independent) run_independent(auctioneer, producers, consumers, f);

  // All in one joint round (and the ones left in another, as a runner does).
  std::vector<TaskSpec> joint;
  for (std::size_t t = 0; t < n; ++t) joint.push_back(transport_task("j" + std::to_string(t), producers[t], consumers[t]));
  const auto j0 = Clock::now();
  auto rounds = auctioneer.run_rounds(joint, 0.5, 50);
  const double joint_wall = since(j0);
  if (!rounds) {
    std::fprintf(stderr, "joint round refused: %s\n", rounds.error().message().c_str());
    std::exit(1);
  }
  const std::size_t allocated = rounds->allocated();
  if (allocated != n) std::fprintf(stderr, "joint: %zu of %zu tasks allocated\n", allocated, n);
  f.joint.push_back(static_cast<double>(allocated) / joint_wall);
  f.joint_rounds += rounds->rounds;
  f.joint_tasks += n;
  f.messages_joint += static_cast<double>(rounds->messages);
  if (allocated == n) {
    double joint_total = 0.0;
    for (const AuctionOutcome& o : rounds->tasks) joint_total += o.winner->cost;
    f.joint_ratios.push_back(joint_total / optimal(cost));
  }
  for (std::size_t t = 0; t < n; ++t) auctioneer.release("j" + std::to_string(t), 0.6);
}

}  // namespace

int main(int argc, char** argv) {
  int instances = 3;
  unsigned seed = 1;
  int domain = 210;
  std::string mode = "threads";
  std::vector<std::size_t> sizes{2, 10, 50};
  long child = -1;
  bool independent = true;
  std::size_t independent_upto = static_cast<std::size_t>(-1);  // --independent-upto N: only for fleets up to N
  std::string security_mode = "off", security_dir;
  std::vector<Pose2D> child_poses;
  bool child_fleet = false;
  std::size_t per_fleet = 0;  // --mode fleet: robots per fleet process (0: all in one)
  static constexpr const char* kUsage =
      "usage: auction_dds_bench [--robots 2,10,50] [--instances K] [--mode threads|processes|fleet]\n"
      "                         [--per-fleet K] [--domain D] [--seed S] [--independent 0|1] [--independent-upto N]\n"
      "                         [--security off|on|both]\n";
  static const std::set<std::string> kOptions = {"--instances", "--seed",         "--domain",  "--mode",
                                                 "--independent", "--independent-upto", "--child", "--security",
                                                 "--security-dir", "--per-fleet",      "--fleet",   "--poses",
                                                 "--robots"};
  for (int i = 1; i < argc; i += 2) {  // a typo or a missing value would run the default bench, minutes of it
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (kOptions.count(argv[i]) == 0 || i + 1 >= argc) {
      std::fprintf(stderr, "error: %s %s\n%s", argv[i], kOptions.count(argv[i]) == 0 ? "is not an option" : "needs a value",
                   kUsage);
      return 2;
    }
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--instances")) instances = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--seed")) seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--domain")) domain = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--mode")) mode = argv[i + 1];
    if (!std::strcmp(argv[i], "--independent")) independent = std::atoi(argv[i + 1]) != 0;
    if (!std::strcmp(argv[i], "--independent-upto")) independent_upto = std::stoul(argv[i + 1]);
    if (!std::strcmp(argv[i], "--child")) child = std::atol(argv[i + 1]);
    if (!std::strcmp(argv[i], "--security")) security_mode = argv[i + 1];
    if (!std::strcmp(argv[i], "--security-dir")) security_dir = argv[i + 1];  // a child's
    if (!std::strcmp(argv[i], "--per-fleet")) per_fleet = static_cast<std::size_t>(std::atol(argv[i + 1]));
    if (!std::strcmp(argv[i], "--fleet")) child_fleet = std::atoi(argv[i + 1]) != 0;
    if (!std::strcmp(argv[i], "--poses")) {
      std::vector<double> xy;
      std::stringstream ss(argv[i + 1]);
      for (std::string tok; std::getline(ss, tok, ',');) xy.push_back(std::atof(tok.c_str()));
      for (std::size_t k = 0; k + 1 < xy.size(); k += 2) child_poses.push_back({xy[k], xy[k + 1], 0.0});
    }
    if (!std::strcmp(argv[i], "--robots")) {
      sizes.clear();
      std::stringstream ss(argv[i + 1]);
      for (std::string tok; std::getline(ss, tok, ',');) sizes.push_back(static_cast<std::size_t>(std::stoul(tok)));
    }
  }
  if (mode != "threads" && mode != "processes" && mode != "fleet") {
    std::fprintf(stderr, "--mode is threads, processes or fleet, not %s\n", mode.c_str());
    return 2;
  }
  Catalog catalog;
  PluginLoader loader(catalog);
  loader.add_search_path(COMUTAR_PLUGIN_DIR);
  for (const char* p : {"comutar_localize", "comutar_transport"}) {
    auto info = loader.load(p);
    if (!info) {
      std::fprintf(stderr, "%s\n", info.error().message().c_str());
      return 1;
    }
  }
  if (child >= 0) return run_child(catalog, static_cast<std::size_t>(child), child_poses, domain, security_dir, child_fleet);
  if (mode == "fleet" && security_mode != "off") {
    std::fprintf(stderr, "--mode fleet runs without security (one participant hosts many robots)\n");
    return 2;
  }
  if (security_mode != "off" && security_mode != "on" && security_mode != "both") {
    std::fprintf(stderr, "--security is off, on or both, not %s\n", security_mode.c_str());
    return 2;
  }
  std::vector<bool> secured;
  if (security_mode != "on") secured.push_back(false);
  if (security_mode != "off") secured.push_back(true);
  struct RemovedAtEnd {
    std::string dir;
    ~RemovedAtEnd() {
      std::error_code ec;
      if (!dir.empty()) std::filesystem::remove_all(dir, ec);
    }
  } identities;
  if (security_mode != "off") {
    security_dir = "/tmp/comutar_bench_security_" + std::to_string(::getpid());
    identities.dir = security_dir;
    security::InitOptions io;
    io.dir = security_dir;
    io.participants.push_back({"bench_auctioneer", security::Role::kDispatcher});
    const std::size_t most = *std::max_element(sizes.begin(), sizes.end());
    for (std::size_t i = 0; i < most; ++i) io.participants.push_back({"r" + std::to_string(i), security::Role::kRobot});
    if (Status st = security::init_security(io); !st) {
      std::fprintf(stderr, "cannot issue the identities: %s\n", st.message().c_str());
      return 1;
    }
  }

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-20.0, 20.0);
  auto random_pose = [&] { return Pose2D{coord(rng), coord(rng), 0.0}; };
  std::printf("# auction_dds_bench: over DDS (domain %d), robots as %s, %d instance(s) per size, seed %u\n", domain,
              mode == "threads" ? "participants in this process" : mode == "fleet" ? "hosted by fleet processes (one participant each)" : "one process each", instances, seed);
  std::printf("%7s %10s %10s %10s %12s %10s %13s %12s %13s %12s %13s %11s %8s %9s %13s\n", "robots", "p50_ms", "p99_ms", "tasks/s",
              "samples/auc", "quality", "inproc_p50_ms", "dds/inproc", "joint_tasks/s", "joint_rounds", "joint_samples",
              "joint_qual", "security", "cpu_s", "rss_MB/robot");
  for (std::size_t n : sizes) for (const bool secure : secured) {
    rng.seed(seed + static_cast<unsigned>(n));  // the same instances with and without security
    const std::string sec_dir = secure ? security_dir : std::string();
    Figures f;
    double cpu_s = 0.0, rss_per_robot = 0.0;
    for (int k = 0; k < instances; ++k) {
      std::vector<Pose2D> robots(n), producers(n), consumers(n);
      for (auto& p : robots) p = random_pose();
      for (std::size_t t = 0; t < n; ++t) {
        producers[t] = random_pose();
        consumers[t] = random_pose();
      }
      const auto cost = known_costs(robots, producers, consumers);
      // The baseline: the same instance in process.
      {
        NoDirectory dir;
        std::vector<std::unique_ptr<FixedOdometry>> odo;
        std::vector<std::unique_ptr<Robot>> rs;
        std::vector<std::unique_ptr<AuctionParticipant>> ps;
        InProcessMarket market;
        for (std::size_t i = 0; i < n; ++i) {
          odo.push_back(std::make_unique<FixedOdometry>(robots[i]));
          auto r = Robot::compose(manifest_of(i), catalog, dir, Devices{nullptr, odo.back().get(), nullptr});
          rs.push_back(std::move(r).value());
          (void)rs.back()->activate("localize", 0.0);
          rs.back()->step(0.05);
          ps.push_back(std::make_unique<AuctionParticipant>(*rs.back()));
          market.add(ps.back().get());
        }
        Auctioneer a(market);
        for (std::size_t t = 0; t < n; ++t) {
          const auto t0 = Clock::now();
          (void)a.run(transport_task("b" + std::to_string(t), producers[t], consumers[t]), 0.1);
          f.baseline_us.push_back(since(t0) * 1e6);
        }
        for (auto& r : rs) r->shutdown(1.0);
      }
      // The fleet on DDS.
      std::vector<std::unique_ptr<Node>> nodes;
      std::vector<pid_t> children;
      const double cpu0 = cpu_seconds();
      if (mode == "threads") {
        for (std::size_t i = 0; i < n; ++i) nodes.push_back(make_node(catalog, i, robots[i], domain, sec_dir));
      } else {
        // One process per robot, or per fleet of `group` robots.
        const std::size_t group = mode == "processes" ? 1 : (per_fleet == 0 ? n : per_fleet);
        for (std::size_t i = 0; i < n; i += group) {
          std::string poses;
          for (std::size_t r = i; r < std::min(n, i + group); ++r) {
            poses += (poses.empty() ? "" : ",") + std::to_string(robots[r].x) + "," + std::to_string(robots[r].y);
          }
          const std::string idx = std::to_string(i), dom = std::to_string(domain);
          std::vector<char*> args{argv[0], const_cast<char*>("--child"), const_cast<char*>(idx.c_str()),
                                  const_cast<char*>("--domain"), const_cast<char*>(dom.c_str()),
                                  const_cast<char*>("--poses"), poses.data(),
                                  const_cast<char*>("--fleet"), const_cast<char*>(mode == "fleet" ? "1" : "0"),
                                  const_cast<char*>("--security-dir"), const_cast<char*>(sec_dir.c_str()), nullptr};
          pid_t pid = 0;
          if (posix_spawn(&pid, argv[0], nullptr, nullptr, args.data(), environ) != 0) {
            std::fprintf(stderr, "cannot start robot process %zu\n", i);
            return 1;
          }
          children.push_back(pid);
          // Many participants created at the same instant fail to open their shared-memory
          // ports (Fast DDS 2.9: "open_and_lock_file failed"): start large fleets gradually.
          if (n / group > 20) std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
      }
      {
        DataPlaneOptions o;
        o.domain_id = domain;
        o.participant_name = "bench_auctioneer";
        if (secure) o.security = sec_dir + "/bench_auctioneer";
        auto plane = DataPlane::create(o, catalog.types());
        if (!plane) {
          std::fprintf(stderr, "%s\n", plane.error().message().c_str());
          return 1;
        }
        DdsMarketOptions mo;
        mo.bid_window = 2.0;
        DdsMarket market(**plane, "bench_auctioneer", nullptr, nullptr, {}, mo);
        const auto t0 = Clock::now();
        const double discovery = 60.0 + static_cast<double>(n);
        while (market.live_robots().size() < n && since(t0) < discovery) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        if (market.live_robots().size() < n) {
          const auto live = market.live_robots();
          std::string missing;
          for (std::size_t i = 0; i < n; ++i) {
            if (!live.count("r" + std::to_string(i))) missing += " r" + std::to_string(i);
          }
          std::fprintf(stderr, "only %zu of %zu robots discovered (missing:%s)\n", live.size(), n, missing.c_str());
          end_children(children);  // left running, they would be on the domain of the next run
          return 1;
        }
        // Presence first, then the auction topic's endpoints: give discovery time to match them.
        std::this_thread::sleep_for(std::chrono::milliseconds(500 + 20 * n));
        measure(market, producers, consumers, cost, f, independent && n <= independent_upto);
      }
      double rss = rss_mb(::getpid());
      for (pid_t pid : children) rss += rss_mb(pid);
      rss_per_robot += rss / static_cast<double>(n) / instances;
      nodes.clear();
      end_children(children);
      cpu_s += (cpu_seconds() - cpu0) / instances;
    }
    double quality = 0.0, tps = 0.0, jtps = 0.0, jq = 0.0;
    for (double r : f.ratios) quality += r / static_cast<double>(f.ratios.size());
    for (double r : f.throughput) tps += r / static_cast<double>(f.throughput.size());
    for (double r : f.joint) jtps += r / static_cast<double>(f.joint.size());
    for (double r : f.joint_ratios) jq += r / static_cast<double>(f.joint_ratios.size());
    const double p50 = percentile(f.latencies_ms, 0.5), base = percentile(f.baseline_us, 0.5) * 1e-3;
    const std::string tps_text = f.throughput.empty() ? "-" : std::to_string(static_cast<long>(std::lround(tps)));
    std::printf("%7zu %10.2f %10.2f %10s %12.1f %10.3f %13.3f %11.0fx %13.0f %12.2f %13.1f %11.3f %8s %9.2f %13.1f\n", n, p50,
                percentile(f.latencies_ms, 0.99), tps_text.c_str(), f.messages / static_cast<double>(f.auctions), quality, base,
                p50 / base, jtps, static_cast<double>(f.joint_rounds) / static_cast<double>(f.joint.size()),
                f.messages_joint / static_cast<double>(f.joint_tasks), jq, secure ? "on" : "off", cpu_s, rss_per_robot);
    std::fflush(stdout);
  }
  return 0;
}
