// `comutar robot`: one robot per process (the distributed mode). The robot's body is simulated
// in this process (--devices sim), or is a base behind its standard ROS 2 topics (--devices ros2,
// docs/ros2.md): a real robot's driver, a ROS 2 simulator, or `comutar sim-server`, where every
// robot's body shares one world (--sim-bridge). The robot's data, presence and queries go over DDS.
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "model/format.hpp"
#include "comutar/sim/simulator.hpp"
#include "distributed/robot_node.hpp"
#include "plugin/plugin_loader.hpp"
#include "robot/plugin_watch.hpp"
#include "ros2/ros2_topics.hpp"
#include "security/identity.hpp"
#include "simhost/robot_script.hpp"
#include "simhost/ros2_body.hpp"
#include "simhost/sim_clock.hpp"
#include "simhost/sim_run.hpp"

namespace comutar::cli {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

// The robot's time, safe to read from any thread and outliving every user: the simulator's when
// it is simulated here or heard on rt/clock (--use-sim-time), else the system's (ROS time).
struct RobotClock {
  std::shared_ptr<std::atomic<double>> sim = std::make_shared<std::atomic<double>>(0.0);
  std::atomic<bool> system{false};
  double now() const {
    if (!system.load()) return sim->load();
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
  Status check_body_namespace() const;
  Status attach_devices();
  void report_events();
  Status activate();
  Status load_script();
  void step_at(double t);  // the script's steps due by t, then one control tick
  Status start_query();
  void ask(const Query& query);
  bool tick_on_sim_time(simhost::SimTimePacer& pacer);
  bool ros2() const { return options_.devices == "ros2" || options_.sim_bridge; }
  // The body's ROS 2 namespace: --namespace, else the robot's id.
  const std::string& body_namespace() const { return options_.ros_namespace.empty() ? manifest_.id : options_.ros_namespace; }
  bool use_sim_time() const { return options_.use_sim_time || options_.sim_bridge; }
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
  std::unique_ptr<simhost::Ros2Body> ros2_;
  std::mutex out_;  // stdout, and connection_
  std::shared_ptr<Connection> connection_;
  std::atomic<std::size_t> received_{0};
  std::thread asker_;
  simhost::RobotScript script_;  // this robot's steps of --script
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
  COMUTAR_RETURN_IF_ERROR(check_body_namespace());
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

// Under DDS Security a ROS 2 body's cmd_vel is written in the body's namespace, which the identity's
// permissions must grant: refused here, before the robot joins, rather than by access control later.
Status RobotProcess::check_body_namespace() const {
  if (domain_.security.empty() || !ros2()) return {};
  COMUTAR_ASSIGN_OR_RETURN(const security::Identity id, security::load_identity(domain_.security));
  const std::string ns = "/" + ros2::normalized_namespace(body_namespace());
  const std::string cmd_vel = ros2::topic(ns, "cmd_vel");
  if (id.may_publish(cmd_vel)) return {};
  return Error(ErrorCode::kInvalidArgument,
               "--namespace " + ns + ": the identity in " + domain_.security + " may not write " + cmd_vel +
                   " (its DDS Security permissions grant rt/" + id.name + "/*" +
                   (id.ros_namespace.empty() ? std::string() : " and rt/" + ros2::normalized_namespace(id.ros_namespace) + "/*") +
                   "); issue it for that namespace: comutar security init DIR --participant " + id.name + ":robot:" + ns);
}

// The clock first (--use-sim-time: rt/clock, as a ROS 2 node with use_sim_time; else the
// system's), then the body behind its ROS 2 topics (simhost::Ros2Body): the robot joins the
// market once its whole device path works.
Status RobotProcess::attach_devices() {
  clock_->system = !use_sim_time();
  if (clock_->system) start_ = now();  // what the robot says and --duration count from here
  if (use_sim_time()) COMUTAR_RETURN_IF_ERROR(simhost::follow_clock(node_->plane(), clock_->sim, domain_.wait, domain_.domain, &g_stop));
  simhost::Ros2BodyOptions o;
  o.ns = options_.ros_namespace;
  o.time_step = options_.time_step;
  o.sim_bridge = options_.sim_bridge;
  if (!options_.world.empty()) o.world = world_;
  o.stop = &g_stop;
  COMUTAR_ASSIGN_OR_RETURN(ros2_, simhost::Ros2Body::attach(*node_, manifest_, std::move(o), [clock = clock_] { return clock->now(); },
                                                            [this](const std::string& line) { say(line); }));
  const auto by = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                          std::chrono::duration<double>(domain_.wait));
  return ros2_->ready(by, domain_.wait, domain_.domain);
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
  COMUTAR_ASSIGN_OR_RETURN(script_, simhost::RobotScript::load(options_.script, *node_));
  return {};
}

void RobotProcess::step_at(double t) {
  if (ros2_) ros2_->watch(t);
  script_.run_due(*node_, t - start_, t, [this](const std::string& line) { say(line); });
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
    COMUTAR_RETURN_IF_ERROR(ros2::check_namespace(body_namespace()));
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

// Steps whenever the simulator's clock has moved on by a control period (simhost::SimTimePacer);
// false once it has stood still too long (the simulator ended its run, or died): so does the robot.
bool RobotProcess::tick_on_sim_time(simhost::SimTimePacer& pacer) {
  auto due = pacer.poll(now());
  if (!due) {
    say(due.error().message());
    return false;
  }
  if (*due) step_at(**due);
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
  simhost::SimTimePacer pacer(options_.time_step, domain_.wait);
  auto last_turn = std::chrono::steady_clock::now();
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
      if (!tick_on_sim_time(pacer)) break;
    } else if (ros2()) {
      step_at(now());
    } else {
      simulator_->step();
      clock_->sim->store(simulator_->time());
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
  if (ros2_) ros2_->detach();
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
