#include "simhost/sim_server.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <atomic>
#include <cstring>
#include <map>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <set>
#include <thread>

#include "comutar/sim/simulator.hpp"
#include "allocation/auction.hpp"
#include "simhost/bridge_devices.hpp"
#include "simhost/robot_processes.hpp"
#include "distributed/dds_market.hpp"
#include "allocation/task_supervisor.hpp"
#include "manifest/manifest.hpp"
#include "simhost/run_record.hpp"
#include "simhost/sim_run.hpp"

namespace comutar::simhost {

namespace {

constexpr double kCommandTimeout = 0.3;  // s of simulated time

}  // namespace

SimServerResult run_sim_server(int domain_id, double wait, const SimServerOptions& options) {
  SimServerResult result;
  const SimServerResult failed{1, 0.0, 0.0, {}};
  const auto wall0 = std::chrono::steady_clock::now();
  auto scenario = load_scenario_manifest(options.scenario);
  if (!scenario.ok()) {
    std::cerr << "error: " << scenario.error_text() << "\n";
    return failed;
  }
  const ScenarioManifest& sc = *scenario.value;
  if (sc.world.empty()) {
    std::cerr << "error: " << options.scenario.string() << ": the simulator needs a \"world\"\n";
    return failed;
  }
  auto world = sim::load_world(options.scenario.parent_path() / sc.world);
  if (!world) {
    std::cerr << "error: " << world.error().message() << "\n";
    return failed;
  }
  sim::Simulator simulator(*world, sc.time_step, options.seed);
  DataPlaneOptions dds;
  dds.domain_id = domain_id;
  dds.participant_name = "comutar_sim";
  const auto types = InformationTypeRegistry::with_builtins();
  auto plane = DataPlane::create(dds, types);
  if (!plane) {
    std::cerr << "error: " << plane.error().message() << "\n";
    return failed;
  }
  struct Body {
    std::string id;
    Devices devices;
    std::unique_ptr<SampleWriter> scan, odom;
    std::unique_ptr<SampleReader> cmd;
    double next_scan = 0.0;
    std::mutex mutex;
    std::optional<VelocityCommand> command;  // the newest one received
  };
  std::vector<std::unique_ptr<Body>> bodies;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    const RobotPlacement& place = sc.robots[i];
    Status s = simulator.add_robot(body_of(place.robot, place.pose.value_or(Pose2D{})));
    if (!s.ok()) {
      std::cerr << "error: " << options.scenario.string() << ": /robots/" << i << "/pose: " << s.message() << "\n";
      return failed;
    }
    auto b = std::make_unique<Body>();
    b->id = place.robot.id;
    b->devices = simulator.devices(b->id);
    auto sw = (*plane)->create_writer(sim_topic(b->id, "scan"), "range-data", sim_sensor_qos());
    auto ow = (*plane)->create_writer(sim_topic(b->id, "odom"), "robot-pose", sim_sensor_qos());
    if (!sw || !ow) {
      std::cerr << "error: " << (!sw ? sw.error() : ow.error()).message() << "\n";
      return failed;
    }
    b->scan = std::move(*sw);
    b->odom = std::move(*ow);
    ReaderEvents ev;
    Body* body = b.get();
    ev.on_sample = [body](const Sample& sample) {  // a DDS thread: hand over to the stepping loop
      if (const auto* c = sample.get<VelocityCommand>()) {
        std::lock_guard<std::mutex> lock(body->mutex);
        body->command = *c;
      }
    };
    auto cr = (*plane)->create_reader(sim_topic(b->id, "cmd_vel"), "velocity-command", sim_command_qos(), ev);
    if (!cr) {
      std::cerr << "error: " << cr.error().message() << "\n";
      return failed;
    }
    b->cmd = std::move(*cr);
    bodies.push_back(std::move(b));
  }
  const double duration = options.duration > 0 ? options.duration : sc.duration;
  RobotProcesses robots({options.self, options.plugin_paths, options.scenario.parent_path(),
                         options.scenario.parent_path() / sc.world, options.out, domain_id, wait,
                         options.spawn_robots});
  if (options.spawn_robots) {
    std::error_code ec;
    if (!options.out.empty()) std::filesystem::create_directories(options.out, ec);
    for (const RobotPlacement& place : sc.robots) {
      if (place.join_at > 0) continue;
      Status st = robots.start(place, 0.0);
      if (!st.ok()) {
        std::cerr << "error: " << st.message() << "\n";
        return failed;
      }
    }
  }
  // The clock starts once every robot of the scenario is on the domain (or after --wait), so
  // that a run does not depend on how fast the robot processes start.
  {
    std::set<std::string> missing;
    for (const RobotPlacement& place : sc.robots) {
      if (place.join_at <= 0) missing.insert(place.robot.id);  // the others come later
    }
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
    while (!missing.empty() && std::chrono::steady_clock::now() < give_up) {
      for (const RobotPresence& p : (*plane)->robots()) missing.erase(p.robot_id);
      for (const auto& [id, how] : robots.exited()) {  // it will not come
        robots.say_exited(id, how, 0.0);
        missing.erase(id);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    for (const auto& id : missing) std::cout << "[sim] robot " << id << " is not on the domain; starting without it\n";
  }
  // With "allocation": "auction" this process is also the scenario's auctioneer and supervisor
  // (TaskSupervisor, as in the embedded mode): each task is announced over DDS at its time and
  // again every second while nobody can take it, and watched through the robots' reports; a
  // robot that leaves the domain (stopped, or its process killed) loses its tasks to re-auction.
  // The world waits while an auction runs, so a run does not depend on how long auctions take.
  std::atomic<double> now{0.0};
  std::unique_ptr<DdsMarket> market;
  std::unique_ptr<Auctioneer> auctioneer;
  std::unique_ptr<DdsTaskObserver> observer;
  std::unique_ptr<TaskSupervisor> supervisor;
  if (sc.allocation == "auction") {
    market = std::make_unique<DdsMarket>(**plane, "auctioneer", nullptr, nullptr, [&] { return now.load(); });
    auctioneer = std::make_unique<Auctioneer>(*market);
    observer = std::make_unique<DdsTaskObserver>(*market);
    supervisor = std::make_unique<TaskSupervisor>(*auctioneer, *observer, sc.tasks, sc.supervision);
  }
  std::set<std::string> halted;  // robots whose laser the fault schedule halted
  std::size_t next_fault = 0;
  std::vector<FaultEntry> faults = sc.faults;
  std::stable_sort(faults.begin(), faults.end(), [](const FaultEntry& x, const FaultEntry& y) { return x.at < y.at; });
  std::cout << "[sim] " << bodies.size() << " robot(s) on domain " << domain_id << ", " << duration << " s at "
            << options.speed << "x real time\n"
            << std::flush;
  // What the figures need, as this process sees it: bodies and boxes from the simulator, what
  // runs on each robot from its reports, task progress from the supervisor.
  RunRecord record_run;
  record_run.motion = market != nullptr;  // the robots report their dynamic windows
  for (const auto& b : bodies) record_run.robots.push_back(b->id);
  double next_record = 0.0;
  std::map<std::string, double> done_so_far;  // task id -> the most of it known done
  auto record = [&](double t) {
    for (const auto& b : bodies) {
      std::string names;
      std::size_t active = 0;
      MotionReport window;  // as the robot last reported it (Fig. 8)
      if (market) {
        if (auto rep = market->latest_report(b->id); rep && robots.running_or_unspawned(b->id)) {
          for (const std::string& inst : rep->active) names += (active++ ? "|" : "") + inst;
          if (rep->window.size() == 5) {
            window.sampled = rep->window[0];
            window.outside = rep->window[1];
            window.blocked = rep->window[2];
            window.refused = rep->window[3];
            window.admissible = rep->window[4];
          }
        }
      }
      record_run.rows.push_back({t, b->id, *simulator.pose(b->id), active, names, window});
    }
    for (const sim::Obstacle& box : simulator.boxes()) record_run.boxes.push_back({t, box});
    if (supervisor) {
      double sum = 0.0;
      for (const TaskRecord& r : supervisor->records()) {
        // A task re-auctioned over what remains keeps what was done: until the new holder's
        // first report (up to 0.5 s) its progress reads 0, which is not the task's.
        double& done = done_so_far[r.spec.id];
        done = std::max(done, r.completed_at ? 1.0 : r.progress);
        sum += done;
        if (r.holder && !r.completed_at) {
          record_run.progress.push_back({t, r.holder->bidder, r.holder->instance, r.progress});
        } else if (r.completed_at && *r.completed_at > t - 0.1 - 1e-9 && r.holder) {
          record_run.progress.push_back({t, r.holder->bidder, r.holder->instance, 1.0});
        }
      }
      if (!supervisor->records().empty()) {
        result.task_progress.emplace_back(t, sum / static_cast<double>(supervisor->records().size()));
      }
    }
  };
  const auto period = std::chrono::duration<double>(sc.time_step / options.speed);
  auto next = std::chrono::steady_clock::now();
  while (simulator.time() < duration - 1e-9) {
    for (auto& b : bodies) {
      // A command older than kCommandTimeout (the robot fell silent or behind) stops the body,
      // as a robot driver's cmd_vel watchdog does.
      std::lock_guard<std::mutex> lock(b->mutex);
      if (b->command && simulator.time() - b->command->stamp <= kCommandTimeout) {
        b->devices.drive->command(b->command->linear, b->command->angular);
      } else {
        b->devices.drive->command(0.0, 0.0);
      }
    }
    simulator.step();
    const double t = simulator.time();
    now = t;
    if (options.spawn_robots) {
      for (const auto& [id, how] : robots.exited()) robots.say_exited(id, how, t);
      for (const RobotPlacement& place : sc.robots) {
        if (place.join_at > 0 && place.join_at <= t + 1e-9 && !robots.started(place.robot.id)) {
          std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] robot " << place.robot.id << " joins\n"
                    << std::flush;
          if (Status st = robots.start(place, t); !st.ok()) std::cerr << "error: " << st.message() << "\n";
        }
        if (place.leave_at && *place.leave_at <= t + 1e-9 && robots.running(place.robot.id)) {
          std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] robot " << place.robot.id
                    << " leaves (stopped cleanly)\n"
                    << std::flush;
          robots.stop(place.robot.id);
        }
      }
    }
    if (!options.out.empty() && t + 1e-9 >= next_record) {
      next_record = t + 0.1;
      record(t);
    }
    while (next_fault < faults.size() && faults[next_fault].at <= t + 1e-9) {
      const FaultEntry& f = faults[next_fault++];
      halted.insert(f.robot);
      record_run.faults.push_back(t);
      std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] fault: " << f.robot << "'s " << f.halt
                << " halts (its scans stop)\n"
                << std::flush;
    }
    if (supervisor) {
      for (const std::string& line : supervisor->tick(t)) std::cout << "[sim] " << line << "\n" << std::flush;
      if (supervisor->all_completed()) {
        if (!options.out.empty()) record(t);
        break;
      }
    }
    for (auto& b : bodies) {
      if (auto o = b->devices.odometry->pose(t)) (void)b->odom->write(Sample::of(*o, t));
      if (t + 1e-9 >= b->next_scan && halted.count(b->id) == 0) {
        b->next_scan = t + 0.1;  // 10 Hz, the laser's rate
        if (auto scan = b->devices.range_sensor->scan(t)) (void)b->scan->write(Sample::of(*scan, t));
      }
    }
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  if (supervisor) {
    for (const std::string& line : task_summary(supervisor->records())) std::cout << "[sim] " << line << "\n";
    // Every robot lets go of what it still holds.
    for (const TaskRecord& r : supervisor->records()) {
      if (r.holder && !r.completed_at) auctioneer->release(r.spec.id, simulator.time());
    }
  }
  robots.stop_all();
  result.duration = simulator.time();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (auto& b : bodies) {
    const Pose2D p = *simulator.pose(b->id);
    std::cout << std::fixed << std::setprecision(3) << "[sim] " << b->id << " at (" << p.x << ", " << p.y << ", "
              << p.theta << ")\n";
  }
  for (const sim::Obstacle& box : simulator.boxes()) {
    std::cout << std::fixed << std::setprecision(3) << "[sim] box " << box.id << " at (" << box.x << ", " << box.y << ", "
              << box.theta << " rad)\n";
  }
  if (!options.out.empty()) {
    std::vector<std::string> lines;
    Status written = write_run_outputs(options.out, *world, record_run, options.images, lines);
    for (const std::string& line : lines) std::cout << "[sim] " << line << "\n";
    if (!written.ok()) {
      std::cerr << "error: " << written.message() << "\n";
      result.code = 1;
    }
  }
  return result;
}

}  // namespace comutar::simhost
