#include "simhost/sim_server.hpp"

#include <algorithm>
#include <functional>
#include <atomic>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include <unistd.h>

#include "allocation/task_supervisor.hpp"
#include "comutar/sim/simulator.hpp"
#include "dispatch/task_client.hpp"
#include "dispatch/task_json.hpp"
#include "dispatch/task_table.hpp"
#include "distributed/dds_market.hpp"
#include "manifest/manifest.hpp"
#include "model/format.hpp"
#include "ros2/ros2_topics.hpp"
#include "simhost/dispatcher_process.hpp"
#include "simhost/robot_processes.hpp"
#include "simhost/run_record.hpp"
#include "simhost/sim_run.hpp"
#include "simhost/world_map.hpp"
#include "security/identity.hpp"

namespace comutar::simhost {

namespace {

constexpr double kCommandTimeout = 0.3;  // s of simulated time
const std::string kOdometryType{InformationTypeOf<ros2::Odometry>::name};
const std::string kScanType{InformationTypeOf<ros2::LaserScan>::name};
const std::string kTwistType{InformationTypeOf<ros2::Twist>::name};
const std::string kMapType{InformationTypeOf<ros2::OccupancyGrid>::name};

// One simulated body on the domain, as a ROS 2 base driver has it (docs/ros2.md): its odometry
// and laser writers on rt/<robot>/odom and rt/<robot>/scan, its cmd_vel reader, and the newest
// command with the simulated time it came at (handed over from a DDS thread to the stepping loop
// under `mutex`).
struct Body {
  std::string id;
  Devices devices;
  std::unique_ptr<SampleWriter> scan, odom;
  std::unique_ptr<SampleReader> cmd;
  double next_scan = 0.0;
  std::mutex mutex;
  std::optional<ros2::Twist> command;
  double command_at = 0.0;
  bool said_still = false;  // its robot's "has not moved" was logged (record thread only)
  double radius = 0.2;
  Pose2D last_pose{};       // where it was when it last moved 2 cm, and when (stepping loop)
  double moved_at = 0.0;
};

// One run of the sim-server: everything run_sim_server does, one step per method. All of it runs
// on the calling thread except the bodies' command callbacks (DDS threads, under Body::mutex).
class SimServer {
 public:
  SimServer(int domain, double wait, const SimServerOptions& options) : domain_(domain), wait_(wait), options_(options) {}
  ~SimServer();
  SimServer(const SimServer&) = delete;
  SimServer& operator=(const SimServer&) = delete;

  // Loads the scenario and its world, joins the domain, creates every body's topics.
  Status open();
  Result<SimServerSummary> run();

 private:
  Status add_bodies();
  Status start_robots();
  void wait_for_robots();
  bool connected(const std::string& robot) const;
  void hold_clock_until(const std::function<bool()>& done, double seconds);
  void wait_for_first_rounds();
  void say_if_still(Body& b, const DdsMarket::Report& rep, double t);
  std::string blocking_body(const Body& b, double t) const;
  Status start_dispatcher();
  Status submit_tasks();
  std::vector<TaskRecord> task_records() const;
  bool all_completed() const;
  void record(double t);
  void drive_bodies();
  void come_and_go(double t);
  void strike_faults(double t);
  bool supervise(double t);  // true once every task is done
  void publish_sensors(double t);
  void publish_clock(double t);
  bool wait_for_auctions();
  bool stopped(double t);  // a stop signal came: said once
  Status finish();

  const int domain_;
  const double wait_;
  const SimServerOptions& options_;
  SimServerSummary result_;
  const std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  ScenarioManifest scenario_;
  sim::WorldSpec world_;
  std::unique_ptr<sim::Simulator> simulator_;
  std::unique_ptr<DataPlane> plane_;
  std::vector<std::unique_ptr<Body>> bodies_;
  std::optional<RobotProcesses> robots_;
  double duration_ = 0.0;
  // The simulated time on rt/clock: the robots' (--use-sim-time) and, with "allocation":
  // "auction", the dispatcher process's, whose task table and the robots' reports this one follows.
  ClockTopic* clock_ = nullptr;
  std::unique_ptr<SampleWriter> map_;  // rt/map, transient local: the world's static obstacles
  std::atomic<double> now_{0.0};  // the simulator's time, for the DDS threads
  std::atomic<bool> dispatcher_supervising_{false};  // it said so (its relay thread)
  std::unique_ptr<DdsMarket> market_;  // the robots' reports: what runs where, and how far
  std::string name_ = "comutar_sim";    // on the market (under DDS Security, its certificate's)
  // Under DDS Security, the folder of this process's identity and its siblings'.
  std::filesystem::path fleet_folder() const {
    return options_.security.empty() ? std::filesystem::path() : std::filesystem::path(options_.security).parent_path();
  }
  std::optional<TaskClient> tasks_;
  std::unique_ptr<DispatcherProcess> dispatcher_;
  std::filesystem::path store_;
  bool temporary_store_ = false;
  int stopped_by_ = 0;            // the signal that ended the run early
  std::string dispatcher_lost_;  // how the dispatcher's process ended, when it ended on its own
  mutable std::mutex table_mutex_;
  std::map<std::string, TaskStatusMessage> table_;  // the dispatcher's task table, by task id
  // The fault schedule, in time order, and the robots whose laser it halted.
  std::vector<FaultEntry> faults_;
  std::size_t next_fault_ = 0;
  std::set<std::string> halted_;
  // What the figures need, as this process sees it.
  RunRecord record_;
  double next_record_ = 0.0;
  // The records so far are written out every kFlushEvery of wall clock, so that a run killed
  // (SIGKILL, a crash) keeps what it recorded; the figures come at the end only.
  static constexpr std::chrono::seconds kFlushEvery{5};
  std::chrono::steady_clock::time_point next_flush_ = std::chrono::steady_clock::now() + kFlushEvery;
  bool flush_failed_ = false;
  void flush_records();
  std::map<std::string, double> done_so_far_;  // task id -> the most of it known done
};

Status SimServer::open() {
  if (options_.robots_per_process == 0) {
    return Error(ErrorCode::kInvalidArgument, "robots per process: at least 1");
  }
  COMUTAR_ASSIGN_OR_RETURN(scenario_, load_scenario_manifest(options_.scenario).result());
  if (scenario_.world.empty()) {
    return Error(ErrorCode::kInvalidArgument, options_.scenario.string() + ": the simulator needs a \"world\"");
  }
  COMUTAR_ASSIGN_OR_RETURN(world_, sim::load_world(options_.scenario.parent_path() / scenario_.world));
  simulator_ = std::make_unique<sim::Simulator>(world_, scenario_.time_step, options_.seed);
  DataPlaneOptions dds;
  dds.domain_id = domain_;
  dds.participant_name = "comutar_sim";
  dds.transport = options_.transport;
  dds.security = options_.security;
  if (!options_.security.empty()) {
    COMUTAR_ASSIGN_OR_RETURN(const security::Identity id, security::load_identity(options_.security));
    name_ = id.name;  // its name on the market is its certificate's
  }
  const auto types = InformationTypeRegistry::with_builtins();
  COMUTAR_ASSIGN_OR_RETURN(plane_, DataPlane::create(dds, types));
  // As a ROS 2 simulator: a node, its time on rt/clock, the world's static obstacles on rt/map.
  COMUTAR_RETURN_IF_ERROR(plane_->advertise_ros_node("comutar_sim", "/"));
  COMUTAR_ASSIGN_OR_RETURN(clock_, plane_->clock());
  COMUTAR_ASSIGN_OR_RETURN(map_, plane_->create_writer(ros2::topic("", "map"), kMapType, ros2::map_qos()));
  COMUTAR_RETURN_IF_ERROR(map_->write(Sample::of(occupancy_of(world_), 0.0)));
  return add_bodies();
}

Status SimServer::add_bodies() {
  for (std::size_t i = 0; i < scenario_.robots.size(); ++i) {
    const RobotPlacement& place = scenario_.robots[i];
    const sim::RobotSpec spec = body_of(place.robot, place.pose.value_or(Pose2D{}));
    Status s = simulator_->add_robot(spec);
    if (!s.ok()) {
      return Error(s.error().code(), options_.scenario.string() + ": /robots/" + std::to_string(i) + "/pose: " + s.message());
    }
    auto b = std::make_unique<Body>();
    b->id = place.robot.id;
    b->radius = spec.radius;
    b->last_pose = spec.start;
    b->devices = simulator_->devices(b->id);
    COMUTAR_ASSIGN_OR_RETURN(b->scan, plane_->create_writer(ros2::topic(b->id, "scan"), kScanType, ros2::sensor_qos()));
    COMUTAR_ASSIGN_OR_RETURN(b->odom, plane_->create_writer(ros2::topic(b->id, "odom"), kOdometryType, ros2::sensor_qos()));
    ReaderEvents ev;
    Body* body = b.get();
    ev.on_sample = [this, body](const Sample& sample) {  // a DDS thread: hand over to the stepping loop
      if (const auto* c = sample.get<ros2::Twist>()) {
        std::lock_guard<std::mutex> lock(body->mutex);
        body->command = *c;
        body->command_at = now_.load();
      }
    };
    COMUTAR_ASSIGN_OR_RETURN(b->cmd, plane_->create_reader(ros2::topic(b->id, "cmd_vel"), kTwistType, ros2::command_qos(), ev));
    bodies_.push_back(std::move(b));
  }
  return {};
}

Status SimServer::start_robots() {
  robots_.emplace(RobotProcessOptions{options_.self, options_.plugin_paths, options_.scenario, options_.scenario.parent_path(),
                                      options_.scenario.parent_path() / scenario_.world, options_.out, domain_, wait_,
                                      options_.spawn_robots, options_.transport, options_.restart_after,
                                      fleet_folder(), options_.trust_plugin_paths, options_.step_timeout,
                                      options_.robots_per_process});
  if (!options_.spawn_robots) return {};
  std::error_code ec;
  if (!options_.out.empty()) std::filesystem::create_directories(options_.out, ec);
  for (const auto& group : initial_groups(scenario_.robots, options_.robots_per_process)) {
    COMUTAR_RETURN_IF_ERROR(robots_->start(group, 0.0));
  }
  return {};
}

// The clock starts once every robot of the scenario is on the domain (or after --wait; for the
// robot processes started here, as long as they wait themselves, kSpawnedDiscoveryWait: under packet
// loss discovery alone takes seconds, and a robot still missing at t = 0 loses the first
// auctions), so that a run does not depend on how fast the robot processes start. Meanwhile the bodies' sensors at
// t = 0 go out every 100 ms: a robot joins the market only once it has its devices.
void SimServer::wait_for_robots() {
  std::set<std::string> missing;
  for (const RobotPlacement& place : scenario_.robots) {
    if (place.join_at <= 0) missing.insert(place.robot.id);  // the others come later
  }
  const double wait = options_.spawn_robots ? std::max(wait_, kSpawnedDiscoveryWait) : wait_;
  hold_clock_until(
      [&] {
        for (const RobotPresence& p : plane_->robots()) {
          if (connected(p.robot_id)) missing.erase(p.robot_id);
        }
        for (const auto& [id, how] : robots_->exited()) {  // it will not come
          robots_->say_exited(id, how, 0.0);
          missing.erase(id);
        }
        return missing.empty();
      },
      wait);
  for (const auto& id : missing) {
    const bool present = std::ranges::any_of(plane_->robots(), [&](const RobotPresence& p) { return p.robot_id == id; });
    std::cout << "[sim] robot " << id
              << (present ? " is on the domain but its topics are not all matched here (" + ros2::topic(id, "*") + ", the auction's)"
                          : " is not on the domain")
              << "; starting without it\n";
  }
}

// The clock stands at its start until `done` (or `seconds` of wall clock, or a stop signal);
// meanwhile every body's sensors and the clock go out every 100 ms (a robot's clock is its
// odometry's stamps).
void SimServer::hold_clock_until(const std::function<bool()>& done, double seconds) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto next = std::chrono::steady_clock::now();
  while (!done() && std::chrono::steady_clock::now() < give_up && !stopped(0.0)) {
    if (std::chrono::steady_clock::now() >= next) {
      for (auto& b : bodies_) b->next_scan = simulator_->time();
      publish_sensors(simulator_->time());
      publish_clock(simulator_->time());
      next += std::chrono::milliseconds(100);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// The clock starts once the dispatcher supervises (it waits up to its --expect-wait for the
// robots to be matched on every auction topic) and has run a first round for every task due at
// t = 0: a world that ran meanwhile had Fig. 6's laser fault at t = 8 come before the push
// began, and come and go's first transport start at t = 16.
void SimServer::wait_for_first_rounds() {
  if (!tasks_) return;
  hold_clock_until(
      [this] {
        if (!dispatcher_supervising_) return false;
        std::lock_guard<std::mutex> lock(table_mutex_);
        return std::ranges::none_of(scenario_.tasks, [&](const TaskEntry& task) {
          auto it = table_.find(task.id);
          return task.at <= 0 && (it == table_.end() || it->second.state == "pending");
        });
      },
      std::max(wait_, kSpawnedDiscoveryWait) + 5.0);
}

// Its body's three topics are matched both ways here, and with an auction, every auction topic
// (this process follows the robots' reports): under packet loss each is discovered on its own,
// and a robot whose commands this process cannot hear yet would stand still.
bool SimServer::connected(const std::string& robot) const {
  if (market_ && !plane_->auction_matched(robot)) return false;
  for (const auto& b : bodies_) {
    if (b->id != robot) continue;
    return b->cmd->matched_writers() > 0 && b->odom->matched_readers() > 0 && b->scan->matched_readers() > 0;
  }
  return true;  // not a body of this simulator
}

// With "allocation": "auction" the scenario's tasks go to the task service: a `comutar
// dispatcher --sim-clock` process started here (docs/dispatcher.md) is the auctioneer and the
// supervisor, on the time this process publishes on rt/clock. It starts before the robots, so
// that it has listened to the domain (it settles before it takes over) by the time they are on
// it; its lines are printed here as it says them.
Status SimServer::start_dispatcher() {
  if (scenario_.allocation != "auction") return {};
  market_ = std::make_unique<DdsMarket>(*plane_, name_, nullptr, nullptr, [this] { return now_.load(); });
  COMUTAR_ASSIGN_OR_RETURN(TaskClient client, TaskClient::create(*plane_, "sim-" + std::to_string(getpid())));
  tasks_.emplace(std::move(client));
  tasks_->on_status([this](const TaskStatusMessage& status) {
    std::lock_guard<std::mutex> lock(table_mutex_);
    table_[status.task_id] = status;
  });
  if (options_.out.empty()) {
    store_ = std::filesystem::temp_directory_path() / ("comutar-sim-" + std::to_string(getpid()) + ".db");
    temporary_store_ = true;
  } else {
    std::error_code ec;
    std::filesystem::create_directories(options_.out, ec);
    store_ = options_.out / "tasks.db";
  }
  const std::string security = options_.security.empty() ? std::string() : (fleet_folder() / "dispatcher").string();
  DispatcherProcessOptions o{.self = options_.self, .store = store_, .domain = domain_, .supervision = scenario_.supervision,
                             .id = "dispatcher", .transport = options_.transport, .expect = {}, .expect_wait = 0.0,
                             .holder_lease = options_.holder_lease, .security = security,
                             .http_port = options_.http_port, .http_host = options_.http_host,
                             .http_token = options_.http_token, .world = options_.scenario.parent_path() / scenario_.world};
  // The robots there from the start are heard before anything is announced (as long as this
  // process waits for them itself).
  for (const RobotPlacement& place : scenario_.robots) {
    if (place.join_at <= 0) o.expect.push_back(place.robot.id);
  }
  o.expect_wait = options_.spawn_robots ? std::max(wait_, kSpawnedDiscoveryWait) : wait_;
  // Its "t=… supervising N robot(s)" line: it has heard the robots it expects and announces from
  // here on (docs/dispatcher.md).
  COMUTAR_ASSIGN_OR_RETURN(dispatcher_, DispatcherProcess::start(o, [this](const std::string& line) {
    if (line.find(" supervising ") != std::string::npos) dispatcher_supervising_ = true;
    std::cout << ("[dispatcher] " + line + "\n") << std::flush;
  }));
  std::cout << "[sim] started the dispatcher (pid " << dispatcher_->pid() << ", store " << store_.string()
            << ", on this simulator's clock)\n"
            << std::flush;
  return {};
}

// Every task of the scenario, submitted as `comutar task submit` would (each stored before it
// is acknowledged, inserted at its `at`), once the dispatcher is active. A task the dispatcher
// refuses fails the run: it says why (the robot that accomplishes it may still be joining the
// dispatcher's view of the domain, so a refusal is tried again for a few seconds first).
Status SimServer::submit_tasks() {
  if (!tasks_) return {};
  const double timeout = std::max(wait_, kSpawnedDiscoveryWait) + 10.0;
  for (const TaskEntry& task : scenario_.tasks) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    for (;;) {
      auto reply = tasks_->request(submission_of(task), timeout);
      if (!reply) {
        return Error(ErrorCode::kFailedPrecondition, "the dispatcher did not answer within " + format_number(timeout) +
                                                  " s (its lines above say why)");
      }
      if (reply->accepted) break;
      if (std::chrono::steady_clock::now() >= give_up) {
        return Error(ErrorCode::kInvalidArgument, options_.scenario.string() + ": task " + task.id +
                                                      " refused by the dispatcher: " + reply->error);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  }
  if (!scenario_.tasks.empty()) {
    std::cout << "[sim] " << scenario_.tasks.size() << " task(s) stored by the dispatcher\n" << std::flush;
  }
  return {};
}

// Every task of the scenario completed, as the table shows it (every step: no records built).
bool SimServer::all_completed() const {
  std::lock_guard<std::mutex> lock(table_mutex_);
  return !scenario_.tasks.empty() && std::all_of(scenario_.tasks.begin(), scenario_.tasks.end(), [&](const TaskEntry& task) {
    auto it = table_.find(task.id);
    return it != table_.end() && it->second.state == "completed";
  });
}

// The scenario's tasks as the dispatcher's table shows them (one not in it yet: waiting).
std::vector<TaskRecord> SimServer::task_records() const {
  std::vector<TaskRecord> out;
  std::lock_guard<std::mutex> lock(table_mutex_);
  for (const TaskEntry& task : scenario_.tasks) {
    if (auto it = table_.find(task.id); it != table_.end()) {
      out.push_back(record_of(it->second));
    } else {
      TaskRecord r;
      r.spec = TaskSpec{task.id, task.kind, Parameters(task.params)};
      out.push_back(std::move(r));
    }
  }
  return out;
}

SimServer::~SimServer() {
  if (tasks_) tasks_->on_status({});
  if (dispatcher_) dispatcher_->stop();
  if (temporary_store_) {
    std::error_code ec;
    for (const char* tail : {"", "-wal", "-shm"}) std::filesystem::remove(store_.string() + tail, ec);
  }
}

// Bodies and boxes from the simulator, what runs on each robot from its reports, task progress
// from the supervisor.
void SimServer::record(double t) {
  for (const auto& b : bodies_) {
    std::string names;
    std::size_t active = 0;
    MotionReport window;  // as the robot last reported it (Fig. 8)
    if (market_) {
      if (auto rep = market_->latest_report(b->id); rep && robots_->running_or_unspawned(b->id)) {
        for (const std::string& inst : rep->active) names += (active++ ? "|" : "") + inst;
        window.sampled = rep->window.sampled;
        window.outside = rep->window.outside;
        window.blocked = rep->window.blocked;
        window.refused = rep->window.refused;
        window.admissible = rep->window.admissible;
      }
    }
    record_.rows.push_back({t, b->id, *simulator_->pose(b->id), active, names, window});
  }
  for (const sim::Obstacle& box : simulator_->boxes()) record_.boxes.push_back({t, box});
  if (!tasks_) return;
  double sum = 0.0;
  const std::vector<TaskRecord> records = task_records();
  for (TaskRecord r : records) {
    // The holder's own newest report on the task, fresher than the table's checkpoints.
    if (r.holder && !r.completed_at) {
      if (auto rep = market_->report(r.spec.id, r.holder->bidder); rep && rep->round == r.holder->round && rep->progress >= 0) {
        r.progress = rep->progress;
      }
    }
    // A task re-auctioned over what remains keeps what was done: until the new holder's first
    // report (up to 0.5 s) its progress reads 0, which is not the task's.
    double& done = done_so_far_[r.spec.id];
    done = std::max(done, r.completed_at ? 1.0 : r.progress);
    sum += done;
    if (r.holder && !r.completed_at && r.state == TaskRecord::State::kRunning) {
      record_.progress.push_back({t, r.holder->bidder, r.holder->instance, r.progress});
    } else if (r.completed_at && *r.completed_at > t - 0.1 - 1e-9 && r.holder) {
      record_.progress.push_back({t, r.holder->bidder, r.holder->instance, 1.0});
    }
  }
  if (!records.empty()) result_.task_progress.emplace_back(t, sum / static_cast<double>(records.size()));
}

// A robot that reports it has not got anywhere for report_still_after (while an action asks it
// to move) is logged here once per episode, as the embedded run logs it.
void SimServer::say_if_still(Body& b, const DdsMarket::Report& rep, double t) {
  const bool still = rep.motion.still_for + 1e-9 >= MotionSettings{}.report_still_after;
  if (still && !b.said_still) {
    std::cout << std::fixed << std::setprecision(1) << "[sim] t=" << t << " robot " << b.id << " has not moved for "
              << rep.motion.still_for << " s: " << rep.motion.still_because << blocking_body(b, t) << "\n";
  }
  b.said_still = still;
}

// "; against r2's body (0.02 m apart), which has not moved for 12.0 s (its process is gone)":
// the world knows what the robot's laser only sees as an obstacle. Empty when no still body
// touches it (kTouching between the outlines).
std::string SimServer::blocking_body(const Body& b, double t) const {
  constexpr double kTouching = 0.15;  // m
  const Pose2D p = *simulator_->pose(b.id);
  const Body* nearest = nullptr;
  double gap = kTouching;
  for (const auto& other : bodies_) {
    if (other.get() == &b) continue;
    const Pose2D q = *simulator_->pose(other->id);
    const double d = std::hypot(p.x - q.x, p.y - q.y) - b.radius - other->radius;
    if (d <= gap && t - other->moved_at >= MotionSettings{}.report_still_after) {
      gap = d;
      nearest = other.get();
    }
  }
  if (nearest == nullptr) return {};
  const bool gone = options_.spawn_robots && !robots_->running(nearest->id);
  return "; against " + nearest->id + "'s body (" + format_fixed(std::max(0.0, gap), 2) + " m apart), which has not moved for " +
         format_fixed(t - nearest->moved_at, 1) + " s" + (gone ? " (its process is gone)" : "");
}

// A command older than kCommandTimeout (the robot fell silent or behind) stops the body, as a
// robot driver's cmd_vel watchdog does.
void SimServer::drive_bodies() {
  for (auto& b : bodies_) {
    std::lock_guard<std::mutex> lock(b->mutex);
    if (b->command && simulator_->time() - b->command_at <= kCommandTimeout) {
      b->devices.drive->command(b->command->linear, b->command->angular);
    } else {
      b->devices.drive->command(0.0, 0.0);
    }
  }
}

void SimServer::come_and_go(double t) {
  if (!options_.spawn_robots) return;
  for (const auto& [id, how] : robots_->exited()) robots_->say_exited(id, how, t);
  if (Status st = robots_->restart_if_due(t); !st.ok()) std::cerr << "error: " << st.message() << "\n";
  for (const RobotPlacement& place : scenario_.robots) {
    if (place.join_at > 0 && place.join_at <= t + 1e-9 && !robots_->started(place.robot.id)) {
      std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] robot " << place.robot.id << " joins\n"
                << std::flush;
      if (Status st = robots_->start(place, t); !st.ok()) std::cerr << "error: " << st.message() << "\n";
    }
    if (place.leave_at && *place.leave_at <= t + 1e-9 && robots_->running(place.robot.id)) {
      std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] robot " << place.robot.id
                << " leaves (stopped cleanly)\n"
                << std::flush;
      robots_->stop(place.robot.id);
    }
  }
}

void SimServer::strike_faults(double t) {
  while (next_fault_ < faults_.size() && faults_[next_fault_].at <= t + 1e-9) {
    const FaultEntry& f = faults_[next_fault_++];
    halted_.insert(f.robot);
    record_.faults.push_back(t);
    std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] fault: " << f.robot << "'s " << f.halt
              << " halts (its scans stop)\n"
              << std::flush;
  }
}

// Done once the dispatcher's table shows every task completed; over when its process ended.
bool SimServer::supervise(double t) {
  if (!dispatcher_) return false;
  if (auto how = dispatcher_->exited()) {
    dispatcher_lost_ = "the dispatcher process ended on its own (" + *how + ")";
    std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] " << dispatcher_lost_ << "\n" << std::flush;
    return true;
  }
  if (!all_completed()) return false;
  if (!options_.out.empty()) record(t);
  return true;
}

// The world waits while the dispatcher runs a round (announced, not yet awarded), as it did
// when the auction ran in this loop: a run does not depend on how long auctions take. True when
// it waited; at most 5 s, in case the award was lost.
bool SimServer::stopped(double t) {
  if (stopped_by_ != 0) return true;
  if (options_.stop_signal == nullptr || options_.stop_signal->load() == 0) return false;
  stopped_by_ = options_.stop_signal->load();
  std::cout << std::fixed << std::setprecision(1) << "[sim t=" << t << "] stopped by signal " << stopped_by_
            << ": the run ends here as it would at its end\n"
            << std::flush;
  return true;
}

bool SimServer::wait_for_auctions() {
  if (!market_ || market_->open_rounds() == 0) return false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (market_->open_rounds() > 0 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void SimServer::publish_clock(double t) {
  if (clock_ == nullptr) return;
  if (Status s = clock_->publish(t); !s.ok()) std::cerr << "error: " << s.message() << "\n";
}

void SimServer::publish_sensors(double t) {
  for (auto& b : bodies_) {
    if (auto o = b->devices.odometry->pose(t)) {
      const auto [v, w] = simulator_->velocity(b->id).value_or(std::make_pair(0.0, 0.0));
      (void)b->odom->write(Sample::of(odometry_of(*o, v, w, t), t));
    }
    if (t + 1e-9 >= b->next_scan && halted_.count(b->id) == 0) {
      b->next_scan = t + kScanPeriod;
      if (auto scan = b->devices.range_sensor->scan(t)) (void)b->scan->write(Sample::of(laser_scan_of(*scan, t), t));
    }
  }
}

Result<SimServerSummary> SimServer::run() {
  COMUTAR_RETURN_IF_ERROR(start_dispatcher());
  COMUTAR_RETURN_IF_ERROR(start_robots());
  wait_for_robots();
  if (!stopped(0.0)) COMUTAR_RETURN_IF_ERROR(submit_tasks());
  wait_for_first_rounds();
  duration_ = options_.duration > 0 ? options_.duration : scenario_.duration;
  faults_ = scenario_.faults;
  std::stable_sort(faults_.begin(), faults_.end(), [](const FaultEntry& x, const FaultEntry& y) { return x.at < y.at; });
  std::cout << "[sim] " << bodies_.size() << " robot(s) on domain " << domain_ << ", " << duration_ << " s at "
            << options_.speed << "x real time\n"
            << std::flush;
  record_.motion = market_ != nullptr;  // the robots report their dynamic windows
  for (const auto& b : bodies_) record_.robots.push_back(b->id);
  mark_tasks(scenario_, record_);
  const auto period = std::chrono::duration<double>(scenario_.time_step / options_.speed);
  auto next = std::chrono::steady_clock::now();
  while (simulator_->time() < duration_ - 1e-9) {
    if (stopped(simulator_->time())) break;
    if (wait_for_auctions()) next = std::chrono::steady_clock::now();
    drive_bodies();
    simulator_->step();
    const double t = simulator_->time();
    now_ = t;
    publish_clock(t);
    come_and_go(t);
    if (t + 1e-9 >= next_record_) {
      next_record_ = t + 0.1;
      for (auto& b : bodies_) {
        const Pose2D p = *simulator_->pose(b->id);
        if (std::hypot(p.x - b->last_pose.x, p.y - b->last_pose.y) > 0.02) {
          b->last_pose = p;
          b->moved_at = t;
        }
      }
      for (auto& b : bodies_) {
        if (auto rep = market_ ? market_->latest_report(b->id) : std::nullopt) say_if_still(*b, *rep, t);
      }
      if (!options_.out.empty()) record(t);
      flush_records();
    }
    strike_faults(t);
    if (supervise(t)) break;
    publish_sensors(t);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    // Behind by more than a few steps (a stall: the machine, a slow step): the pace starts again
    // from now rather than racing through simulated time to catch up, which would leave the
    // robots' control and progress deadlines behind.
    if (const auto now = std::chrono::steady_clock::now(); now > next + 5 * period) next = now;
    std::this_thread::sleep_until(next);
  }
  COMUTAR_RETURN_IF_ERROR(finish());
  if (stopped_by_ != 0) {
    return Error(ErrorCode::kFailedPrecondition,
                 "the run was stopped by signal " + std::to_string(stopped_by_) + " at t=" + format_fixed(simulator_->time()) +
                     (options_.out.empty() ? "" : "; what it recorded is in " + options_.out.string()));
  }
  if (!dispatcher_lost_.empty()) return Error(ErrorCode::kFailedPrecondition, dispatcher_lost_ + "; every task and step so far is in " + store_.string());
  return result_;
}

void SimServer::flush_records() {
  if (options_.out.empty() || flush_failed_ || std::chrono::steady_clock::now() < next_flush_) return;
  next_flush_ = std::chrono::steady_clock::now() + kFlushEvery;
  std::vector<std::string> lines;
  if (Status s = write_run_outputs(options_.out, world_, record_, false, lines); !s.ok()) {
    std::cerr << "error: cannot write the records so far: " << s.message() << "\n";
    flush_failed_ = true;  // said once; the end tries again and fails the run
  }
}

// The summary, every robot lets go of what it still holds, and the records and figures.
Status SimServer::finish() {
  if (tasks_) {
    // The summary from the table as the dispatcher left it; then it stops (its store keeps every
    // task and step), before the robots do, so that their leaving re-auctions nothing.
    for (const std::string& line : task_summary(task_records())) std::cout << "[sim] " << line << "\n" << std::flush;
    result_.all_tasks_completed = scenario_.tasks.empty() || all_completed();
    tasks_->on_status({});
    dispatcher_->stop();
  }
  robots_->stop_all();
  result_.duration = simulator_->time();
  result_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  for (auto& b : bodies_) {
    const Pose2D p = *simulator_->pose(b->id);
    std::cout << std::fixed << std::setprecision(3) << "[sim] " << b->id << " at (" << p.x << ", " << p.y << ", "
              << p.theta << ")";
    if (auto rep = market_ ? market_->latest_report(b->id) : std::nullopt) {  // as its robot last said
      if (!rep->lead.empty() && rep->progress >= 0) {
        std::cout << ", " << rep->lead << " " << std::setprecision(0) << 100.0 * rep->progress << "%";
      }
      std::cout << motion_summary(rep->motion.stalls, rep->motion.stopped, rep->motion.still_for,
                                  rep->motion.still_because);
    }
    std::cout << "\n";
  }
  for (const sim::Obstacle& box : simulator_->boxes()) {
    std::cout << std::fixed << std::setprecision(3) << "[sim] box " << box.id << " at (" << box.x << ", " << box.y
              << ", " << box.theta << " rad)\n";
  }
  if (options_.out.empty()) return {};
  std::vector<std::string> lines;
  Status written = write_run_outputs(options_.out, world_, record_, options_.images, lines);
  for (const std::string& line : lines) std::cout << "[sim] " << line << "\n";
  return written;
}

}  // namespace

Result<SimServerSummary> run_sim_server(int domain, double wait, const SimServerOptions& options) {
  SimServer server(domain, wait, options);
  COMUTAR_RETURN_IF_ERROR(server.open());
  return server.run();
}

}  // namespace comutar::simhost
