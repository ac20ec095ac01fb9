// `comutar fleet MANIFEST...`: many robots in one process (simhost/fleet.hpp, docs/fleet.md).
// Their bodies share one simulated world; one DDS participant hosts them all, and each is still
// its own robot on the domain. Runs in real time until --duration, SIGINT or SIGTERM.
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "model/format.hpp"
#include "plugin/plugin_loader.hpp"
#include "robot/plugin_watch.hpp"
#include "simhost/fleet.hpp"
#include "simhost/sim_clock.hpp"

namespace comutar::cli {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

// What every robot says, one line each: "[<robot> t=<s>] <what>".
class Say {
 public:
  explicit Say(const simhost::Fleet& fleet) : fleet_(fleet) {}
  void operator()(const std::string& who, const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::cout << "[" << who << " t=" << format_fixed(fleet_.time(), 2) << "] " << line << "\n" << std::flush;
  }

 private:
  const simhost::Fleet& fleet_;
  std::mutex mutex_;  // one line at a time, from any thread
};

Result<std::unique_ptr<simhost::Fleet>> make_fleet(const CommonOptions& common, const DomainOptions& domain,
                                                   const FleetCommandOptions& options, PluginLoader& loader,
                                                   const Catalog& catalog) {
  if (!domain.security.empty() && std::filesystem::exists(std::filesystem::path(domain.security) / "cert.pem")) {
    return Error(ErrorCode::kInvalidArgument,
                 "--security " + domain.security + " is one participant's identity; a fleet takes the folder of its robots' "
                 "identities (the DIR of `comutar security init`), each robot's in DIR/<robot id>");
  }
  std::vector<RobotManifest> manifests;
  for (const auto& file : options.manifests) {
    COMUTAR_ASSIGN_OR_RETURN(RobotManifest m, load_robot_with_plugins(file, common, loader));
    manifests.push_back(std::move(m));
  }
  COMUTAR_ASSIGN_OR_RETURN(auto robots, simhost::fleet_copies(manifests, options.copies));
  simhost::FleetOptions fo;
  fo.dds.domain_id = domain.domain;
  fo.dds.transport = domain.transport;
  fo.identities = domain.security;  // under DDS Security, a participant per robot
  fo.time_step = options.time_step;
  fo.seed = options.seed;
  fo.spacing = options.spacing;
  fo.sim_bridge = options.sim_bridge;
  fo.script = options.script;
  fo.map_from_topic = options.sim_bridge && options.world.empty();
  fo.world.name = "empty";
  if (!options.world.empty()) {
    COMUTAR_ASSIGN_OR_RETURN(fo.world, sim::load_world(options.world));
  }
  return simhost::Fleet::create(std::move(robots), catalog, fo);
}

// One tick per time step of wall clock, or (--sim-bridge) whenever the simulator's clock has
// moved on by a time step. A process that did not run for a lease (SIGSTOP, a starved machine)
// lets every robot's tasks go before it moves again (RobotNode::resumed_after).
// A simulator's clock that stands still too long ends the run, as the simulator's end does.
void run(simhost::Fleet& fleet, const FleetCommandOptions& options, const DomainOptions& domain, Say& say) {
  const auto period = std::chrono::duration<double>(options.time_step);
  simhost::SimTimePacer pacer(options.time_step, domain.wait);
  auto next = std::chrono::steady_clock::now();
  auto last_turn = next;
  double last_ran = fleet.time();
  while (!g_stop && (options.duration <= 0 || fleet.time() < options.duration - 1e-9)) {
    const auto turn = std::chrono::steady_clock::now();
    if (const double gap = std::chrono::duration<double>(turn - last_turn).count(); gap >= fleet.node(0).lease()) {
      say("fleet", "this process did not run for " + format_fixed(gap, 1) + " s (paused, or starved of the processor)");
      for (std::size_t i = 0; i < fleet.size(); ++i) fleet.node(i).resumed_after(gap, fleet.time(), last_ran);
      next = turn;
    }
    last_turn = turn;
    last_ran = fleet.time();
    if (options.sim_bridge) {
      auto due = pacer.poll(fleet.time());
      if (!due) {
        say("fleet", due.error().message());
        return;
      }
      if (*due) fleet.step_at(**due);
      continue;
    }
    fleet.step();
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
}

}  // namespace

int fleet(const CommonOptions& common, const DomainOptions& domain, const FleetCommandOptions& options) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto made = make_fleet(common, domain, options, loader, catalog);
  if (!made) {
    std::cerr << "error: " << made.error().message() << "\n";
    return 1;
  }
  simhost::Fleet& f = **made;
  Say say(f);
  std::string ids;
  for (std::size_t i = 0; i < f.size(); ++i) {
    RobotNode& n = f.node(i);
    const std::string id = n.robot().id();
    ids += (i ? " " : "") + id;
  }
  f.on_say([&say](const std::string& who, const std::string& line) { say(who, line); });
  say("fleet", std::to_string(f.size()) + " robots (" + ids + ") on DDS " + f.describe());
  // A plugin stuck in step() stops every robot of the fleet: they all leave the domain, so that
  // their tasks move, and the process ends.
  PluginWatch::watchdog(common.step_timeout, [&f](const std::string&) {
    for (DataPlane* p : f.participants()) leave_within(*p, 3.0, "the fleet's");
  });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (Status attached = f.attach_bodies(domain.wait, &g_stop); !attached.ok()) {
    std::cerr << "error: " << attached.message() << "\n";
    return 1;
  }
  if (options.sim_bridge) say("fleet", "every robot's body is attached (rt/<robot>/odom, scan, cmd_vel); on the market");
  for (std::size_t i = 0; i < f.size(); ++i) {  // each on the market now
    RobotNode& n = f.node(i);
    const std::string id = n.robot().id();
    n.market().on_event([&say, id](const std::string& line) { say(id, line); });
    n.demands().on_event([&say, id](const std::string& line) { say(id, line); });
  }
  run(f, options, domain, say);
  say("fleet", "stopped");
  f.stop();
  return 0;
}

}  // namespace comutar::cli
