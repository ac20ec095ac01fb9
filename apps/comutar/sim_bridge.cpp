#include "sim_bridge.hpp"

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
#include "auction.hpp"
#include "commands.hpp"
#include "dds_market.hpp"
#include "task_supervisor.hpp"
#include "manifest.hpp"
#include "run_record.hpp"
#include "sim_run.hpp"

namespace comutar::cli {

std::string sim_topic(const std::string& robot, const char* what) { return "rt/sim/" + robot + "/" + what; }

namespace {

constexpr double kCommandTimeout = 0.3;  // s of simulated time

// The robot processes a one-command distributed run starts: `comutar robot --sim-bridge`, one per
// scenario robot, its output in out/<robot>.log (or discarded).
class Robots {
 public:
  Robots(const SimServerOptions& options, std::filesystem::path world, int domain, double wait)
      : options_(options), world_(std::move(world)), domain_(domain), wait_(wait) {}
  ~Robots() { stop_all(); }
  Status start(const RobotPlacement& place, double t) {
    const std::filesystem::path dir = options_.scenario.parent_path();
    std::vector<std::string> args{options_.self.string()};
    for (const std::string& p : options_.plugin_paths) args.insert(args.end(), {"--plugin-path", p});
    args.insert(args.end(), {"robot", (dir / place.manifest).string(), "--sim-bridge", "--world", world_.string(), "-d", std::to_string(domain_), "-w",
                             std::to_string(std::max(wait_, 10.0))});
    if (place.pose) {
      args.insert(args.end(), {"--pose", std::to_string(place.pose->x), std::to_string(place.pose->y),
                               std::to_string(place.pose->theta)});
    }
    const std::string log = options_.out.empty() ? "/dev/null" : (options_.out / (place.robot.id + ".log")).string();
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, 1, 2);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, options_.self.c_str(), &files, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&files);
    if (rc != 0) return Error(ErrorCode::kInternal, "cannot start the process of robot " + place.robot.id + ": " + std::strerror(rc));
    std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] started robot " << place.robot.id
              << " (pid " << pid << ", log " << log << ")\n"
              << std::flush;
    pids_[place.robot.id] = {pid, false};
    return {};
  }
  bool started(const std::string& id) const { return pids_.count(id) != 0; }
  bool running(const std::string& id) const {
    auto it = pids_.find(id);
    return it != pids_.end() && !it->second.stopped;
  }
  // Robots this process did not start are someone else's: what they report counts.
  bool running_or_unspawned(const std::string& id) const { return !options_.spawn_robots || running(id); }
  // Robots whose process ended without being told to, and how ("exit status 1"), each once.
  std::vector<std::pair<std::string, std::string>> exited() {
    std::vector<std::pair<std::string, std::string>> out;
    for (auto& [id, child] : pids_) {
      if (child.stopped || child.pid <= 0) continue;
      int status = 0;
      if (waitpid(child.pid, &status, WNOHANG) != child.pid) continue;
      child.pid = 0;
      child.stopped = true;
      out.emplace_back(id, WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status))
                                               : "exit status " + std::to_string(WEXITSTATUS(status)));
    }
    return out;
  }
  void say_exited(const std::string& id, const std::string& how, double t) const {
    std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] the process of robot " << id
              << " ended on its own (" << how << ")"
              << (options_.out.empty() ? "" : "; its log: " + (options_.out / (id + ".log")).string()) << "\n"
              << std::flush;
  }
  // A clean stop: the robot releases what it holds and leaves the domain (reaped at the end).
  void stop(const std::string& id) {
    auto it = pids_.find(id);
    if (it == pids_.end() || it->second.stopped) return;
    kill(it->second.pid, SIGTERM);
    it->second.stopped = true;
  }
  void stop_all() {
    for (auto& [id, child] : pids_) {
      if (!child.stopped) kill(child.pid, SIGTERM);
      child.stopped = true;
    }
    for (auto& [id, child] : pids_) {
      if (child.pid > 0) waitpid(child.pid, nullptr, 0);
      child.pid = 0;
    }
  }

 private:
  struct Child {
    pid_t pid = 0;  // 0 once reaped
    bool stopped = false;
  };
  const SimServerOptions& options_;
  std::filesystem::path world_;
  int domain_;
  double wait_;
  std::map<std::string, Child> pids_;
};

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
    auto sw = (*plane)->create_writer(sim_topic(b->id, "scan"), "range-data", sensor_qos());
    auto ow = (*plane)->create_writer(sim_topic(b->id, "odom"), "robot-pose", sensor_qos());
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
    auto cr = (*plane)->create_reader(sim_topic(b->id, "cmd_vel"), "velocity-command", command_qos(), ev);
    if (!cr) {
      std::cerr << "error: " << cr.error().message() << "\n";
      return failed;
    }
    b->cmd = std::move(*cr);
    bodies.push_back(std::move(b));
  }
  const double duration = options.duration > 0 ? options.duration : sc.duration;
  Robots robots(options, options.scenario.parent_path() / sc.world, domain_id, wait);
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

int sim_server(const DomainOptions& domain, const SimServerOptions& options) {
  return run_sim_server(domain.domain, domain.wait, options).code;
}

}  // namespace comutar::cli
