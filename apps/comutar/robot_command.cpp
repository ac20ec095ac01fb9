// `comutar robot`: one robot per process (the distributed mode). The robot's body is simulated
// in this process, or (--sim-bridge) in `comutar sim-server` over DDS, where every robot's body
// shares one world; the robot's data, presence and queries go over DDS.
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <mutex>
#include <thread>

#include "comutar/sim/simulator.hpp"
#include "commands.hpp"
#include "plugin/plugin_loader.hpp"
#include "distributed/robot_node.hpp"
#include "simhost/bridge_devices.hpp"
#include "simhost/sim_run.hpp"

namespace comutar::cli {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

}  // namespace

int robot(const CommonOptions& common, const DomainOptions& domain, const RobotOptions& options) {
  auto manifest = load_robot_manifest(options.manifest);
  if (!manifest.ok()) {
    for (const auto& e : manifest.errors) std::cerr << "error: " << e.to_string() << "\n";
    return 1;
  }
  const RobotManifest& m = *manifest.value;
  Catalog catalog;
  PluginLoader loader(catalog);
  for (const auto& p : common.plugin_paths) loader.add_search_path(p);
  for (const auto& dir : plugin_search_paths(m)) loader.add_search_path(dir);
  add_shipped_plugin_path(loader, common);
  for (const auto& plugin : m.plugins) {
    auto info = loader.load(plugin);
    if (!info) {
      std::cerr << "error: " << info.error().message() << "\n";
      return 1;
    }
  }
  sim::WorldSpec world;
  world.name = "empty";
  if (!options.world.empty()) {
    auto w = sim::load_world(options.world);
    if (!w) {
      std::cerr << "error: " << w.error().message() << "\n";
      return 1;
    }
    world = *w;
  }
  // The body: simulated here, or in `comutar sim-server` behind the DDS bridge (whose odometry
  // stamps are then this robot's clock).
  sim::Simulator simulator(world, options.time_step, options.seed);
  if (!options.sim_bridge) {
    Status placed = simulator.add_robot(simhost::body_of(m, {options.pose[0], options.pose[1], options.pose[2]}));
    if (!placed.ok()) {
      std::cerr << "error: " << placed.message() << "\n";
      return 1;
    }
  }
  std::shared_ptr<simhost::BridgeDevices> bridge;
  auto now = [&] { return bridge ? bridge->clock().value_or(0.0) : simulator.time(); };
  RobotNodeOptions node_options;
  node_options.dds.domain_id = domain.domain;
  auto node = RobotNode::create(m, catalog, options.sim_bridge ? Devices{} : simulator.devices(m.id), node_options, now);
  if (!node) {
    std::cerr << "error: " << node.error().message() << "\n";
    return 1;
  }
  if (options.sim_bridge) {
    auto b = simhost::BridgeDevices::create((*node)->plane(), m.id);
    if (!b) {
      std::cerr << "error: " << b.error().message() << "\n";
      return 1;
    }
    bridge = std::move(*b);
    (*node)->robot().set_devices(bridge->devices());
    // Wait for the simulator's first odometry: until then there is no clock.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(domain.wait);
    while (!bridge->clock() && std::chrono::steady_clock::now() < give_up && !g_stop) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!bridge->clock()) {
      std::cerr << "error: no simulator publishes " << simhost::sim_topic(m.id, "odom") << " on domain " << domain.domain
                << " (start comutar sim-server first, or raise --wait)\n";
      return 1;
    }
  }
  if (options.sim_bridge || !options.world.empty()) (*node)->robot().enable_motion(simhost::motion_of(m, world));
  std::mutex out;
  auto say = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(out);
    std::cout << "[" << m.id << " t=" << now() << "] " << line << "\n" << std::flush;
  };
  (*node)->market().on_event(say);
  (*node)->demands().on_event(say);
  (*node)->plane().on_presence([&](PresenceChange c, const RobotPresence& p) {
    if (p.robot_id != m.id) say("robot " + p.robot_id + (c == PresenceChange::kJoined ? " joined" : " left"));
  });
  for (const auto& inst : options.activate) {
    Status s = (*node)->activate(inst, now());
    if (!s.ok()) {
      std::cerr << "error: cannot activate " << inst << ": " << s.message() << "\n";
      return 1;
    }
    say("activated " + inst);
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // The query, if any, runs beside the control loop: answers come while the robot keeps going.
  std::shared_ptr<Connection> connection;
  std::atomic<std::size_t> received{0};
  std::thread asker;
  if (!options.query.empty()) {
    auto q = parse_query(options.query);
    if (!q) {
      std::cerr << "error: " << q.error().message() << "\n";
      return 1;
    }
    asker = std::thread([&, query = *q] {
      auto answers = (*node)->queries().ask(query, domain.wait, 1);
      if (!answers || answers->empty()) {
        say(answers ? "no answer to " + query.to_string() : "query failed: " + answers.error().message());
        return;
      }
      const auto& a = answers->front();
      ReaderEvents events;
      events.on_sample = [&](const Sample& s) {
        ++received;
        std::string extra;
        if (const auto* r = s.get<RangeData>()) extra = " ranges=" + std::to_string(r->ranges.size());
        say("sample " + s.type() + " stamp=" + std::to_string(s.stamp()) + extra);
      };
      events.on_deadline_missed = [&] { say("deadline missed on " + a.topic); };
      auto c = (*node)->queries().connect(query, a, events);
      if (!c) {
        say("connect failed: " + c.error().message());
        return;
      }
      say("connected to " + a.producer + "/" + a.instance + " on " + a.topic + " (" + (*c)->qos().describe() + ")");
      std::lock_guard<std::mutex> lock(out);
      connection = *c;
    });
  }

  // Real time: one tick per time step of wall clock.
  const auto period = std::chrono::duration<double>(options.time_step);
  auto next = std::chrono::steady_clock::now();
  bool was_open = false;
  double stepped = -1.0;
  auto last_tick = std::chrono::steady_clock::now();
  while (!g_stop && (options.duration <= 0 || now() < options.duration - 1e-9)) {
    if (bridge) {
      // Step whenever the simulator's clock has moved on by a control period.
      const double t = now();
      if (t < stepped + options.time_step - 1e-6) {
        // The simulator's clock stands still: it has ended its run (or died). So does the robot.
        if (std::chrono::steady_clock::now() - last_tick > std::chrono::seconds(3)) {
          say("the simulator's clock has stood still for 3 s: stopping");
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      last_tick = std::chrono::steady_clock::now();
      stepped = t;
      (*node)->step(t);
    } else {
      simulator.step();
      (*node)->step(simulator.time());
    }
    {
      std::lock_guard<std::mutex> lock(out);
      if (connection && connection->open()) was_open = true;
    }
    if (was_open) {
      std::shared_ptr<Connection> c;
      {
        std::lock_guard<std::mutex> lock(out);
        c = connection;
      }
      if (c && !c->open()) {
        say("connection closed after its duration, " + std::to_string(received.load()) + " samples");
        was_open = false;
      }
    }
    if (bridge) continue;  // paced by the simulator
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  if (asker.joinable()) asker.join();
  for (const auto& inst : options.activate) {
    for (const auto& port : (*node)->robot().manifest_of(inst)->outputs) {
      say("published " + std::to_string((*node)->published(inst, port.name)) + " samples on " + inst + "/" + port.name);
    }
  }
  say("stopped");
  // The bridge's writers belong to the node's participant: the robot stops (its last commands
  // go out), then the bridge goes, then the node.
  (*node)->stop(now());
  bridge.reset();
  return 0;
}

}  // namespace comutar::cli
