#include "sim_bridge.hpp"

#include <atomic>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <set>
#include <thread>

#include "comutar/sim/simulator.hpp"
#include "auction.hpp"
#include "commands.hpp"
#include "dds_market.hpp"
#include "task_supervisor.hpp"
#include "manifest.hpp"
#include "sim_run.hpp"

namespace comutar::cli {

std::string sim_topic(const std::string& robot, const char* what) { return "rt/sim/" + robot + "/" + what; }

namespace {

constexpr double kCommandTimeout = 0.3;  // s of simulated time

ConnectionQos sensor_qos() {
  ConnectionQos q;
  q.reliability = Reliability::kBestEffort;  // the newest sample matters, not every one
  q.history_depth = 1;
  return q;
}

ConnectionQos command_qos() {
  ConnectionQos q;  // reliable, depth 1: the last command always arrives
  return q;
}

}  // namespace

struct BridgeDevices::Impl {
  std::string robot;
  mutable std::mutex mutex;
  std::optional<RangeData> scan;
  std::optional<RobotPose> odom;
  std::unique_ptr<SampleReader> scan_reader, odom_reader;
  std::unique_ptr<SampleWriter> cmd_writer;

  struct Laser final : RangeSensor {
    Impl* impl = nullptr;
    std::optional<RangeData> scan(Time t) override {
      std::lock_guard<std::mutex> lock(impl->mutex);
      if (!impl->scan || t - impl->scan->stamp > 0.5) return std::nullopt;  // silent: halted or gone
      return impl->scan;
    }
  } laser;
  struct Odometry final : OdometrySource {
    Impl* impl = nullptr;
    std::optional<RobotPose> pose(Time /*t*/) override {
      std::lock_guard<std::mutex> lock(impl->mutex);
      return impl->odom;
    }
  } odometry;
  struct Drive final : VelocityActuator {
    Impl* impl = nullptr;
    void command(double linear, double angular) override {
      VelocityCommand c;
      {
        std::lock_guard<std::mutex> lock(impl->mutex);
        c.stamp = impl->odom ? impl->odom->stamp : 0.0;
      }
      c.robot_id = impl->robot;
      c.linear = linear;
      c.angular = angular;
      (void)impl->cmd_writer->write(Sample::of(c, c.stamp));
    }
  } drive;
};

Result<std::unique_ptr<BridgeDevices>> BridgeDevices::create(DataPlane& plane, const std::string& robot) {
  std::unique_ptr<BridgeDevices> b(new BridgeDevices());
  b->impl_ = std::make_unique<Impl>();
  Impl* impl = b->impl_.get();
  impl->robot = robot;
  impl->laser.impl = impl->odometry.impl = impl->drive.impl = impl;
  ReaderEvents scans;
  scans.on_sample = [impl](const Sample& s) {
    if (const auto* d = s.get<RangeData>()) {
      std::lock_guard<std::mutex> lock(impl->mutex);
      impl->scan = *d;
    }
  };
  auto sr = plane.create_reader(sim_topic(robot, "scan"), "range-data", sensor_qos(), scans);
  if (!sr) return sr.error();
  impl->scan_reader = std::move(*sr);
  ReaderEvents odoms;
  odoms.on_sample = [impl](const Sample& s) {
    if (const auto* p = s.get<RobotPose>()) {
      std::lock_guard<std::mutex> lock(impl->mutex);
      if (!impl->odom || p->stamp >= impl->odom->stamp) impl->odom = *p;
    }
  };
  auto orr = plane.create_reader(sim_topic(robot, "odom"), "robot-pose", sensor_qos(), odoms);
  if (!orr) return orr.error();
  impl->odom_reader = std::move(*orr);
  auto cw = plane.create_writer(sim_topic(robot, "cmd_vel"), "velocity-command", command_qos());
  if (!cw) return cw.error();
  impl->cmd_writer = std::move(*cw);
  return b;
}

BridgeDevices::~BridgeDevices() = default;

Devices BridgeDevices::devices() { return Devices{&impl_->laser, &impl_->odometry, &impl_->drive}; }

std::optional<double> BridgeDevices::clock() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!impl_->odom) return std::nullopt;
  return impl_->odom->stamp;
}

int sim_server(const DomainOptions& domain, const SimServerOptions& options) {
  auto scenario = load_scenario_manifest(options.scenario);
  if (!scenario.ok()) {
    std::cerr << "error: " << scenario.error_text() << "\n";
    return 1;
  }
  const ScenarioManifest& sc = *scenario.value;
  if (sc.world.empty()) {
    std::cerr << "error: " << options.scenario.string() << ": the simulator needs a \"world\"\n";
    return 1;
  }
  auto world = sim::load_world(options.scenario.parent_path() / sc.world);
  if (!world) {
    std::cerr << "error: " << world.error().message() << "\n";
    return 1;
  }
  sim::Simulator simulator(*world, sc.time_step, options.seed);
  DataPlaneOptions dds;
  dds.domain_id = domain.domain;
  dds.participant_name = "comutar_sim";
  const auto types = InformationTypeRegistry::with_builtins();
  auto plane = DataPlane::create(dds, types);
  if (!plane) {
    std::cerr << "error: " << plane.error().message() << "\n";
    return 1;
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
      return 1;
    }
    auto b = std::make_unique<Body>();
    b->id = place.robot.id;
    b->devices = simulator.devices(b->id);
    auto sw = (*plane)->create_writer(sim_topic(b->id, "scan"), "range-data", sensor_qos());
    auto ow = (*plane)->create_writer(sim_topic(b->id, "odom"), "robot-pose", sensor_qos());
    if (!sw || !ow) {
      std::cerr << "error: " << (!sw ? sw.error() : ow.error()).message() << "\n";
      return 1;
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
    auto cr = (*plane)->create_reader(sim_topic(b->id, "cmd_vel"), "velocity-command", command_qos(), ev);
    if (!cr) {
      std::cerr << "error: " << cr.error().message() << "\n";
      return 1;
    }
    b->cmd = std::move(*cr);
    bodies.push_back(std::move(b));
  }
  const double duration = options.duration > 0 ? options.duration : sc.duration;
  // The clock starts once every robot of the scenario is on the domain (or after --wait), so
  // that a run does not depend on how fast the robot processes start.
  {
    std::set<std::string> missing;
    for (const auto& b : bodies) missing.insert(b->id);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(domain.wait);
    while (!missing.empty() && std::chrono::steady_clock::now() < give_up) {
      for (const RobotPresence& p : (*plane)->robots()) missing.erase(p.robot_id);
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
  std::cout << "[sim] " << bodies.size() << " robot(s) on domain " << domain.domain << ", " << duration << " s at "
            << options.speed << "x real time\n"
            << std::flush;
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
    while (next_fault < faults.size() && faults[next_fault].at <= t + 1e-9) {
      const FaultEntry& f = faults[next_fault++];
      halted.insert(f.robot);
      std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] fault: " << f.robot << "'s " << f.halt
                << " halts (its scans stop)\n"
                << std::flush;
    }
    if (supervisor) {
      for (const std::string& line : supervisor->tick(t)) std::cout << "[sim] " << line << "\n" << std::flush;
      if (supervisor->all_completed()) break;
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
    for (const TaskRecord& r : supervisor->records()) {
      std::cout << std::fixed << std::setprecision(1) << "[sim] task " << r.spec.id << ": ";
      if (r.completed_at) {
        std::cout << "completed at t=" << *r.completed_at << " by " << r.holder->bidder;
      } else {
        std::cout << "not completed (" << std::setprecision(0) << 100 * r.progress << "% by its current holder)";
      }
      std::cout << ", allocated " << r.allocations << " time(s)\n";
    }
    if (supervisor->all_completed()) {
      std::cout << std::fixed << std::setprecision(1) << "[sim] all tasks completed: total " << simulator.time()
                << " s\n";
    } else {
      std::cout << "[sim] not every task completed\n";
    }
    // Every robot lets go of what it still holds.
    for (const TaskRecord& r : supervisor->records()) {
      if (r.holder && !r.completed_at) auctioneer->release(r.spec.id, simulator.time());
    }
  }
  for (auto& b : bodies) {
    const Pose2D p = *simulator.pose(b->id);
    std::cout << std::fixed << std::setprecision(3) << "[sim] " << b->id << " at (" << p.x << ", " << p.y << ", "
              << p.theta << ")\n";
  }
  for (const sim::Obstacle& box : simulator.boxes()) {
    std::cout << std::fixed << std::setprecision(3) << "[sim] box " << box.id << " at (" << box.x << ", " << box.y << ", "
              << box.theta << " rad)\n";
  }
  return 0;
}

}  // namespace comutar::cli
