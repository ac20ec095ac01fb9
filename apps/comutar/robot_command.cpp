// `comutar robot`: one robot per process (the distributed mode). The robot's body is simulated
// in this process (--devices sim), or is a base behind its standard ROS 2 topics (--devices ros2,
// docs/ros2.md): a real robot's driver, a ROS 2 simulator, or `comutar sim-server`, where every
// robot's body shares one world (--sim-bridge). The robot's data, presence and queries go over DDS.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <future>
#include <iostream>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "model/format.hpp"
#include "comutar/sim/simulator.hpp"
#include "distributed/robot_node.hpp"
#include "plugin/plugin_loader.hpp"
#include "robot/plugin_watch.hpp"
#include "ros2/occupancy.hpp"
#include "ros2/ros2_devices.hpp"
#include "ros2/ros2_topics.hpp"
#include "model/names.hpp"
#include "simhost/sim_run.hpp"

namespace comutar::cli {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

// Seconds (wall clock) a ROS 2 robot waits for its first scan, its command topic's match and the
// map once its odometry came: a few discovery repairs at heavy loss.
constexpr double kDevicePathWait = 5.0;

// The robot's time, safe to read from any thread and outliving every user: the simulator's when
// it is simulated here or heard on rt/clock (--use-sim-time), else the system's (ROS time).
struct RobotClock {
  std::atomic<double> sim{0.0};
  std::atomic<bool> system{false};
  double now() const {
    if (!system.load()) return sim.load();
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }
};

// One run of `comutar robot`, a step per method. Threads: the calling thread owns everything and
// runs the control loop; DDS and market threads call `say` and the clock, which are safe from
// any thread (the clock is atomic and outlives the devices); the query runs on `asker_`, and
// hands its connection over under `out_`.
class RobotProcess {
 public:
  RobotProcess(const CommonOptions& common, const DomainOptions& domain, const RobotOptions& options)
      : common_(common), domain_(domain), options_(options) {}
  ~RobotProcess() {
    if (asker_.joinable()) asker_.join();
  }

  Status start();  // everything up to the first tick
  void run();      // until the duration, a signal, or the simulator's clock stands still
  void stop();

 private:
  Status load();
  Status create_node();
  Status attach_devices();
  Status wait_for_clock();
  Status take_map(MotionSettings& motion);
  void watch_odometry(double t);
  void report_events();
  Status activate();
  Status load_script();
  void step_at(double t);  // the script's steps due by t, then one control tick
  Status start_query();
  void ask(const Query& query);
  bool tick_on_sim_time(std::chrono::steady_clock::time_point& last_tick, double& stepped);
  bool ros2() const { return options_.devices == "ros2" || options_.sim_bridge; }
  bool use_sim_time() const { return options_.use_sim_time || options_.sim_bridge; }
  std::chrono::steady_clock::time_point last_check_{};  // tick_on_sim_time's previous call
  void watch_connection(bool& was_open);
  double now() const { return clock_->now(); }
  void say(const std::string& line);

  const CommonOptions& common_;
  const DomainOptions& domain_;
  const RobotOptions& options_;
  RobotManifest manifest_;
  Catalog catalog_;
  std::unique_ptr<PluginLoader> loader_;
  sim::WorldSpec world_;
  std::unique_ptr<sim::Simulator> simulator_;
  std::shared_ptr<RobotClock> clock_ = std::make_shared<RobotClock>();
  double start_ = 0.0;  // the robot's clock at its first tick: --duration and --script count from it
  std::unique_ptr<RobotNode> node_;
  std::unique_ptr<ros2::Ros2Devices> ros2_;
  bool stale_said_ = false;                // odometry's staleness was said (and pose actions failed)
  std::vector<std::string> failed_blind_;  // the pose actions failed for it, recovered when it is back
  std::mutex out_;  // stdout, and connection_
  std::shared_ptr<Connection> connection_;
  std::atomic<std::size_t> received_{0};
  std::thread asker_;
  std::vector<ScriptStep> script_;  // this robot's steps of --script, in time order
  std::size_t next_step_ = 0;
};

Status RobotProcess::load() {
  loader_ = std::make_unique<PluginLoader>(catalog_);
  COMUTAR_ASSIGN_OR_RETURN(manifest_, load_robot_with_plugins(options_.manifest, common_, *loader_));
  world_.name = "empty";
  if (!options_.world.empty()) {
    COMUTAR_ASSIGN_OR_RETURN(world_, sim::load_world(options_.world));
  }
  // The body: simulated here, or behind its ROS 2 topics.
  simulator_ = std::make_unique<sim::Simulator>(world_, options_.time_step, options_.seed);
  if (!ros2()) {
    const Pose2D start{options_.pose[0], options_.pose[1], options_.pose[2]};
    COMUTAR_RETURN_IF_ERROR(simulator_->add_robot(simhost::body_of(manifest_, start)));
  }
  return {};
}

Status RobotProcess::create_node() {
  // Under DDS Security a robot is named by its certificate: its peers drop what another name says.
  COMUTAR_ASSIGN_OR_RETURN(const std::string name, name_on_market(domain_, manifest_.id));
  if (name != manifest_.id) {
    return Error(ErrorCode::kInvalidArgument, "robot id '" + manifest_.id + "' is not the name of the certificate in " +
                                                  domain_.security + " ('" + name + "'): its peers would drop all it says");
  }
  RobotNodeOptions node_options;
  node_options.dds.domain_id = domain_.domain;
  node_options.dds.transport = domain_.transport;
  node_options.dds.security = domain_.security;
  node_options.join = !ros2();  // a ROS 2 body's devices come first (attach_devices)
  const Devices devices = ros2() ? Devices{} : simulator_->devices(manifest_.id);
  COMUTAR_ASSIGN_OR_RETURN(node_, RobotNode::create(manifest_, catalog_, devices, node_options,
                                                    [clock = clock_] { return clock->now(); }));
  return {};
}

// The clock first (--use-sim-time: rt/clock, as a ROS 2 node with use_sim_time; else the
// system's), then the body behind its ROS 2 topics. The robot joins the market once its whole
// device path works, not only the odometry: under packet loss each topic is discovered on its own
// (Fast DDS repairs a lost discovery message after a second), and a robot awarded a task before
// its first scan, or before the base hears its commands, stands still. A scan that does not come
// (a halted laser) or an unmatched command topic is said, and waited for no longer than
// kDevicePathWait beyond the odometry.
Status RobotProcess::attach_devices() {
  clock_->system = !use_sim_time();
  if (clock_->system) start_ = now();  // what the robot says and --duration count from here
  if (use_sim_time()) COMUTAR_RETURN_IF_ERROR(wait_for_clock());
  ros2::DeviceOptions device_options;
  device_options.robot = manifest_.id;
  device_options.ns = options_.ros_namespace;
  device_options.stale_after = std::max(0.5, 5 * options_.time_step);
  COMUTAR_ASSIGN_OR_RETURN(ros2_, ros2::Ros2Devices::create(node_->plane(), device_options, [clock = clock_] { return clock->now(); }));
  node_->robot().set_devices(ros2_->devices());
  using Clock = std::chrono::steady_clock;
  auto wait_until = [](const auto& done, auto give_up) {
    while (!done() && Clock::now() < give_up && !g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return done();
  };
  if (!wait_until([this] { return ros2_->odometry_heard(); }, Clock::now() + std::chrono::duration<double>(domain_.wait))) {
    return Error(ErrorCode::kNotFound, "no odometry on " + ros2_->topic_of("odom") + " on domain " + std::to_string(domain_.domain) +
                                           (options_.sim_bridge ? " (start comutar sim-server first, or raise --wait)"
                                                                : " (is the base's driver up, in that namespace? --namespace, or raise --wait)"));
  }
  const auto rest = Clock::now() + std::chrono::duration<double>(std::min(domain_.wait, kDevicePathWait));
  if (!wait_until([this] { return ros2_->scanned(); }, rest)) {
    say("no scan on " + ros2_->topic_of("scan") + " yet (a halted laser?); joining without");
  }
  if (!wait_until([this] { return ros2_->commands_matched(); }, rest)) {
    say("nothing subscribes to " + ros2_->topic_of("cmd_vel") + " yet; joining anyway");
  }
  MotionSettings motion = simhost::motion_of(manifest_, world_);
  if (options_.world.empty()) {
    wait_until([this] { return ros2_->map().has_value(); }, rest);
    COMUTAR_RETURN_IF_ERROR(take_map(motion));
  }
  node_->robot().enable_motion(std::move(motion));
  return {};
}

// --use-sim-time: every time heard on rt/clock moves the robot's clock on (never back).
Status RobotProcess::wait_for_clock() {
  COMUTAR_ASSIGN_OR_RETURN(ClockTopic * topic, node_->plane().clock());
  COMUTAR_RETURN_IF_ERROR(topic->on_time([clock = clock_](double t) {
    double seen = clock->sim.load();
    while (t > seen && !clock->sim.compare_exchange_weak(seen, t)) {
    }
  }));
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(domain_.wait);
  while (topic->writers() == 0 && clock_->sim.load() <= 0.0 && std::chrono::steady_clock::now() < give_up && !g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (topic->writers() == 0) {
    return Error(ErrorCode::kNotFound, std::string("--use-sim-time: no clock on ") + kClockTopic + " on domain " +
                                           std::to_string(domain_.domain) + " (start the simulator first, or raise --wait)");
  }
  return {};
}

// Without --world, the map is rt/map's (nav_msgs/OccupancyGrid, transient local: a map server's
// or the simulator's), taken once; without either, only what the laser sees is avoided.
Status RobotProcess::take_map(MotionSettings& motion) {
  const auto grid = ros2_->map();
  if (!grid) {
    say("no map on rt/map (and no --world): only the obstacles the laser sees are avoided");
    return {};
  }
  auto boxes = ros2::obstacles_of(*grid);
  if (!boxes) return Error(boxes.error().code(), "the map on rt/map: " + boxes.error().message());
  motion.map = std::move(*boxes);
  say("map from rt/map: " + std::to_string(grid->width) + " x " + std::to_string(grid->height) + " cells of " +
      format_number(grid->resolution) + " m, " + std::to_string(motion.map.size()) + " obstacle boxes");
  return {};
}

// A robot never drives blind: once odometry is stale the base gets zero Twists (Ros2Devices),
// and the actions that produce or take the robot's pose fail, so that what needs the pose
// re-forms elsewhere (and this robot does not bid for it with a teammate's pose); they are
// recovered (idle again, and may bid) when odometry comes back.
void RobotProcess::watch_odometry(double t) {
  const bool stale = ros2_->odometry_stale(t);
  if (stale && !stale_said_) {
    stale_said_ = true;
    const std::string why = "odometry on " + ros2_->topic_of("odom") + " is stale (nothing for " +
                            format_fixed(ros2_->stale_for(t), 2) + " s)";
    Robot& robot = node_->robot();
    for (const std::string& inst : robot.instances()) {
      auto st = robot.state(inst);
      if (!st || *st == ActionState::kFailed) continue;
      const ActionManifest* m = robot.manifest_of(inst);
      auto pose = [](const Port& p) { return p.type == "robot-pose"; };
      if (std::none_of(m->outputs.begin(), m->outputs.end(), pose) && std::none_of(m->inputs.begin(), m->inputs.end(), pose)) {
        continue;  // neither makes the pose nor moves by it
      }
      if (robot.fail(inst, why, t).ok()) failed_blind_.push_back(inst);
    }
    say(why + ": the base is stopped (zero Twist)" +
        (failed_blind_.empty() ? std::string() : "; failed " + join_names(failed_blind_)));
  } else if (!stale && stale_said_) {
    stale_said_ = false;
    for (const std::string& inst : failed_blind_) (void)node_->robot().recover(inst);
    say("odometry on " + ros2_->topic_of("odom") + " is back" +
        (failed_blind_.empty() ? std::string() : "; " + join_names(failed_blind_) + " may take tasks again"));
    failed_blind_.clear();
  }
}

void RobotProcess::say(const std::string& line) {
  std::lock_guard<std::mutex> lock(out_);
  std::cout << "[" << manifest_.id << " t=" << now() - start_ << "] " << line << "\n" << std::flush;
}

void RobotProcess::report_events() {
  auto say = [this](const std::string& line) { this->say(line); };
  node_->market().on_event(say);
  node_->demands().on_event(say);
  node_->plane().on_presence([this](PresenceChange c, const RobotPresence& p) {
    if (p.robot_id != manifest_.id) this->say("robot " + p.robot_id + (c == PresenceChange::kJoined ? " joined" : " left"));
  });
}

Status RobotProcess::activate() {
  for (const auto& inst : options_.activate) {
    Status s = node_->activate(inst, now());
    if (!s.ok()) return Error(s.error().code(), "cannot activate " + inst + ": " + s.message());
    say("activated " + inst);
  }
  return {};
}

Status RobotProcess::load_script() {
  if (options_.script.empty()) return {};
  auto scenario = load_scenario_manifest(options_.script);
  if (!scenario.ok()) {
    std::string text = options_.script.string() + ": not a scenario";
    for (const auto& e : scenario.errors) text += "\nerror: " + e.to_string();
    return Error(ErrorCode::kInvalidArgument, text);
  }
  for (const ScriptStep& step : scenario.value->script) {
    if (step.robot != manifest_.id) continue;
    if (node_->robot().manifest_of(step.action) == nullptr) {
      return Error(ErrorCode::kInvalidArgument, options_.script.string() + ": the script " + to_string(step.op) + "s '" +
                                                    step.action + "', which robot " + manifest_.id + " does not have");
    }
    script_.push_back(step);
  }
  std::stable_sort(script_.begin(), script_.end(), [](const ScriptStep& a, const ScriptStep& b) { return a.at < b.at; });
  return {};
}

void RobotProcess::step_at(double t) {
  if (ros2_) watch_odometry(t);
  while (next_step_ < script_.size() && script_[next_step_].at <= t - start_ + 1e-9) {
    ScriptStep step = script_[next_step_++];
    step.at = t;
    say(describe(node_->apply(step)));
  }
  node_->step(t);
}

// The query, if any, runs beside the control loop: answers come while the robot keeps going.
Status RobotProcess::start_query() {
  if (options_.query.empty()) return {};
  COMUTAR_ASSIGN_OR_RETURN(Query query, parse_query(options_.query));
  asker_ = std::thread([this, query] { ask(query); });
  return {};
}

void RobotProcess::ask(const Query& query) {
  auto answers = node_->queries().ask(query, domain_.wait, 1);
  if (!answers || answers->empty()) {
    say(answers ? "no answer to " + query.to_string() : "query failed: " + answers.error().message());
    return;
  }
  const auto& a = answers->front();
  ReaderEvents events;
  events.on_sample = [this](const Sample& s) {
    ++received_;
    std::string extra;
    if (const auto* r = s.get<RangeData>()) extra = " ranges=" + std::to_string(r->ranges.size());
    say("sample " + s.type() + " stamp=" + std::to_string(s.stamp()) + extra);
  };
  const std::string topic = a.topic;
  events.on_deadline_missed = [this, topic] { say("deadline missed on " + topic); };
  auto c = node_->queries().connect(query, a, events);
  if (!c) {
    say("connect failed: " + c.error().message());
    return;
  }
  say("connected to " + a.producer + "/" + a.instance + " on " + a.topic + " (" + (*c)->qos().describe() + ")");
  std::lock_guard<std::mutex> lock(out_);
  connection_ = *c;
}

Status RobotProcess::start() {
  if (!ros2() && (!options_.ros_namespace.empty() || options_.use_sim_time)) {
    return Error(ErrorCode::kInvalidArgument, "--namespace and --use-sim-time are for --devices ros2");
  }
  COMUTAR_RETURN_IF_ERROR(load());
  if (ros2()) {
    const std::string ns = options_.ros_namespace.empty() ? manifest_.id : options_.ros_namespace;
    COMUTAR_RETURN_IF_ERROR(ros2::check_namespace(ns));
  }
  COMUTAR_RETURN_IF_ERROR(create_node());
  // A plugin stuck in step(): the robot leaves the domain (its tasks move at once) and ends.
  PluginWatch::watchdog(common_.step_timeout, [this](const std::string&) { leave_within(node_->plane(), 3.0, "the robot's"); });
  COMUTAR_RETURN_IF_ERROR(load_script());
  say("DDS " + node_->plane().describe());
  if (ros2()) {
    COMUTAR_RETURN_IF_ERROR(attach_devices());
  } else if (!options_.world.empty()) {
    node_->robot().enable_motion(simhost::motion_of(manifest_, world_));
  }
  COMUTAR_RETURN_IF_ERROR(node_->join());
  report_events();
  COMUTAR_RETURN_IF_ERROR(activate());
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return start_query();
}

// Steps whenever the simulator's clock has moved on by a control period; false once it has stood
// still for 10 s (the simulator ended its run, or died): so does the robot. The world stands
// still on purpose while an auction round is open (up to its learnt window, 3 s at most, and a
// second), which under packet loss is several seconds. Before the clock was first heard, the
// wait is the discovery wait (-w) if longer. Time this process
// did not run (SIGSTOP, a starved machine: calls more than 0.5 s apart) is not the simulator's
// silence: a robot resumed from a pause goes on with the clock it hears next.
bool RobotProcess::tick_on_sim_time(std::chrono::steady_clock::time_point& last_tick, double& stepped) {
  const auto wall = std::chrono::steady_clock::now();
  if (last_check_ != std::chrono::steady_clock::time_point{} && wall - last_check_ > std::chrono::milliseconds(500)) {
    last_tick += wall - last_check_;
  }
  last_check_ = wall;
  const double t = now();
  if (t < stepped + options_.time_step - 1e-6) {
    constexpr double kStillFor = 10.0;
    const double patience = stepped > 0.0 ? kStillFor : std::max(kStillFor, domain_.wait);
    if (std::chrono::steady_clock::now() - last_tick > std::chrono::duration<double>(patience)) {
      say(stepped > 0.0 ? "the simulator's clock has stood still for 10 s: stopping"
                        : "the simulator's clock was not heard within " + format_number(patience) + " s: stopping");
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return true;
  }
  last_tick = std::chrono::steady_clock::now();
  stepped = t;
  step_at(t);
  return true;
}

void RobotProcess::watch_connection(bool& was_open) {
  std::shared_ptr<Connection> c;
  {
    std::lock_guard<std::mutex> lock(out_);
    c = connection_;
  }
  if (c && c->open()) was_open = true;
  if (was_open && c && !c->open()) {
    say("connection closed after its duration, " + std::to_string(received_.load()) + " samples");
    was_open = false;
  }
}

void RobotProcess::run() {
  // Simulated here or on the system's clock: one tick per time step of wall clock; on rt/clock,
  // a tick whenever the simulator's time has moved on by a time step.
  const bool paced_by_clock = ros2() && !clock_->system;
  const auto period = std::chrono::duration<double>(options_.time_step);
  auto next = std::chrono::steady_clock::now();
  bool was_open = false;
  double stepped = -1.0;
  auto last_tick = std::chrono::steady_clock::now();
  auto last_turn = last_tick;
  double last_ran = now();  // mission time of the last turn
  while (!g_stop && (options_.duration <= 0 || now() - start_ < options_.duration - 1e-9)) {
    // A process that did not run past its lease lets its tasks go before it moves again.
    const auto turn = std::chrono::steady_clock::now();
    if (const double gap = std::chrono::duration<double>(turn - last_turn).count(); gap >= node_->lease()) {
      say("this process did not run for " + format_fixed(gap, 1) + " s since t=" + format_fixed(last_ran - start_, 2) +
          " (paused, or starved of the processor)");
      node_->resumed_after(gap, now(), last_ran);
      next = turn;  // and does not race to catch up
    }
    last_turn = turn;
    last_ran = now();
    if (paced_by_clock) {
      const double before = stepped;
      if (!tick_on_sim_time(last_tick, stepped)) break;
      if (stepped == before) continue;  // the simulator's clock has not moved on yet
    } else if (ros2()) {
      step_at(now());
    } else {
      simulator_->step();
      clock_->sim.store(simulator_->time());
      step_at(simulator_->time());
    }
    watch_connection(was_open);
    if (paced_by_clock) continue;
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
}

void RobotProcess::stop() {
  if (asker_.joinable()) asker_.join();
  for (const auto& inst : options_.activate) {
    for (const auto& port : node_->robot().manifest_of(inst)->outputs) {
      say("published " + std::to_string(node_->published(inst, port.name)) + " samples on " + inst + "/" + port.name);
    }
  }
  say("stopped");
  // The devices' readers and writers belong to the node's participant: the robot stops (its last
  // commands go out), then the devices go, then the node. The clock outlives both.
  node_->stop(now());
  ros2_.reset();
}

}  // namespace

int robot(const CommonOptions& common, const DomainOptions& domain, const RobotOptions& options) {
  RobotProcess process(common, domain, options);
  if (Status started = process.start(); !started.ok()) {
    std::cerr << "error: " << started.message() << "\n";
    return 1;
  }
  process.run();
  process.stop();
  return 0;
}

}  // namespace comutar::cli
