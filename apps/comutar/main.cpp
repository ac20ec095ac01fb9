// comutar: validate manifests, show what a plugin provides, run robots, auctions and simulations.
// Each subcommand's options fill a plain struct (commands.hpp); the command is one call.
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "manifest/manifest.hpp"
#include "model/version.hpp"
#include "robot/plugin_watch.hpp"
#include "security/identity.hpp"

namespace {

using namespace comutar::cli;
using comutar::kMaxDuration;
using comutar::kMaxTimeStep;
using comutar::kMinTimeStep;

// A simulation's pace: from a thousandth of real time to a thousand times it.
const CLI::Range kSpeeds(0.001, 1000.0);

// Every command's options, and the command each subcommand runs once parsed.
struct Cli {
  CommonOptions common;
  DomainOptions domain;
  ValidateOptions validate;
  PluginInfoOptions info;
  DemoOptions demo;
  ExplainOptions explain;
  EchoOptions echo;
  AnnounceOptions announce;
  RobotOptions robot;
  FleetCommandOptions fleet;
  unsigned robot_restarts = 0;  // `robot --restarts`
  int argc = 0;                 // the command line, for the supervisor to start the robot again
  char** argv = nullptr;
  comutar::simhost::SimServerOptions server;
  SimOptions sim;
  DispatcherCommandOptions dispatcher;
  TaskCommandOptions task;
  SecurityInitOptions security;
  SecurityRevokeOptions revocation;
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands;

  CLI::Option* add_domain(CLI::App* cmd) {
    cmd->add_option("-d,--domain", domain.domain, "DDS domain id")->check(CLI::Range(0, 232));
    cmd->add_option_function<std::string>(
           "--transport", [this](const std::string& name) { domain.transport = *comutar::parse_transport(name); },
           "DDS transport: default (UDP and shared memory), udp (UDPv4 only: what firewalls and loss tests see), "
           "udp-loopback, shm")
        ->check([](const std::string& name) {
          auto t = comutar::parse_transport(name);
          return t ? std::string() : t.error().message();
        });
    cmd->add_option("--security", domain.security,
                    "DDS Security with this identity folder (DIR/NAME of `comutar security init`; default: $COMUTAR_SECURITY)")
        ->envname(comutar::security::kSecurityEnv);
    return cmd->add_option("-w,--wait", domain.wait, "seconds to wait for robots or answers")->check(CLI::PositiveNumber);
  }
  // A task command waits 5 s for a dispatcher unless told otherwise: discovery and one request.
  std::function<int()> with_task_wait(CLI::Option* wait, std::function<int(const DomainOptions&, const TaskCommandOptions&)> run) {
    return [this, wait, run] {
      if (wait->count() == 0) domain.wait = 5.0;
      return run(domain, task);
    };
  }
  void on(CLI::App* cmd, std::function<int()> run) { commands.emplace_back(cmd, std::move(run)); }

  void add_manifest_commands(CLI::App& app) {
    auto* v = app.add_subcommand("validate", "check a robot or scenario manifest against the plugins it names");
    v->add_option("manifest", validate.manifest, "robot or scenario JSON file")->required();
    on(v, [this] { return comutar::cli::validate(common, validate); });
    auto* p = app.add_subcommand("plugin-info", "print the actions, resource kinds and types a plugin provides");
    p->add_option("plugin", info.plugin, "plugin file, or a name searched for as lib<name>.so")->required();
    on(p, [this] { return plugin_info(common, info); });
    auto* d = app.add_subcommand("demo", "compose a scenario's robots and run its scripted admissions");
    d->add_option("scenario", demo.scenario, "scenario JSON file")->required();
    on(d, [this] { return comutar::cli::demo(common, demo); });
    auto* query = app.add_subcommand("query", "work with queries in the paper's notation");
    query->require_subcommand(1);
    auto* x = query->add_subcommand("explain", "parse a query and show its demands and the QoS it implies");
    x->add_option("query", explain.query, "e.g. \"RANGE_DATA,ANY,[0:-1s],ANY,10Hz,1cm,20s\"")->required();
    x->add_option("--producer-rate", explain.producer_rate_hz, "producer's rate, Hz");
    x->add_option("--sensor-range", explain.sensor_range, "producer's sensor range, m");
    on(x, [this] { return comutar::cli::explain(explain); });
  }

  void add_domain_commands(CLI::App& app) {
    auto* r = app.add_subcommand(
        "robots", "list the robots announced on a DDS domain, with their actions (exit 3: a robot id announced twice)");
    add_domain(r);
    on(r, [this] { return robots(domain); });
    auto* e = app.add_subcommand("echo", "broadcast a query, connect to the first producer that answers, print samples");
    e->add_option("query", echo.query, "the query")->required();
    e->add_option("-n,--count", echo.count, "stop after this many samples");
    add_domain(e);
    on(e, [this] { return comutar::cli::echo(domain, echo); });
    auto* an = app.add_subcommand("announce", "auction a task (or a file's tasks, in one joint round) to the robots on "
                                              "a DDS domain and print the outcome");
    an->add_option("kind", announce.kind, "task kind, e.g. transport");
    an->add_option("--tasks", announce.tasks_file,
                   "a JSON file whose \"tasks\" (a scenario's, or a file with only them) are auctioned together")
        ->check(CLI::ExistingFile);
    an->add_option("--id", announce.id, "task id (default: cli-<pid>)");
    an->add_option("-p,--param", announce.params, "task parameter name=value (repeatable)");
    an->add_option("--window", announce.window, "seconds the announcement stays open")->check(CLI::PositiveNumber);
    an->add_option("--robots", announce.robots,
                   "wait for this many robots before announcing (default: until no new one appears for 1 s)");
    add_domain(an);
    on(an, [this] { return comutar::cli::announce(domain, announce); });
  }

  void add_robot_command(CLI::App& app) {
    auto* rb = app.add_subcommand("robot", "run one robot in this process: its body simulated here, or behind ROS 2 topics");
    rb->add_option("manifest", robot.manifest, "robot manifest")->required();
    rb->add_option("--world", robot.world, "world file: the simulated body's (--devices sim), or the map (--devices ros2; default: rt/map)");
    rb->add_option("--pose", robot.pose, "start pose x y theta")->expected(3);
    rb->add_option("-a,--activate", robot.activate, "action instances to activate")->delimiter(',');
    rb->add_option("-t,--duration", robot.duration, "seconds to run (0: until interrupted)")
        ->check(CLI::Range(0.0, kMaxDuration));
    rb->add_option("--time-step", robot.time_step, "control period, s")->check(CLI::Range(kMinTimeStep, kMaxTimeStep));
    rb->add_option("--seed", robot.seed, "seed of the simulator's random sources");
    rb->add_option("-q,--query", robot.query, "query the domain and print the samples that arrive");
    rb->add_option("--devices", robot.devices,
                   "sim: a body simulated in this process; ros2: a base behind its ROS 2 topics (odom, scan, cmd_vel, map)")
        ->check(CLI::IsMember({"sim", "ros2"}));
    rb->add_option("--namespace", robot.ros_namespace, "with --devices ros2: the topics' namespace (default: the robot's id)");
    rb->add_flag("--use-sim-time", robot.use_sim_time,
                 "with --devices ros2: the robot's clock is rt/clock (a simulator's), not the system's");
    rb->add_flag("--sim-bridge", robot.sim_bridge,
                 "the body is comutar sim-server's on the domain: --devices ros2 --use-sim-time");
    rb->add_option("--script", robot.script,
                   "scenario file: its script's steps for this robot (admit, activate, release) run at their times")
        ->check(CLI::ExistingFile);
    rb->add_option("--restarts", robot_restarts,
                   "run the robot under a supervisor that restarts it up to this many times when a plugin crashes, "
                   "calls exit() or gets stuck (0: no supervisor)");
    add_domain(rb);
    on(rb, [this] {
      if (robot_restarts > 0) return comutar::cli::supervise(argc, argv, robot_restarts);
      comutar::cli::report_end_to_supervisor();
      return comutar::cli::robot(common, domain, robot);
    });
  }

  void add_fleet_command(CLI::App& app) {
    auto* f = app.add_subcommand("fleet", "run many robots in this process: bodies in one simulated world, one DDS "
                                          "participant hosting them all, each still its own robot on the domain");
    f->add_option("manifests", fleet.manifests, "robot manifests")->required()->check(CLI::ExistingFile);
    f->add_option("--copies", fleet.copies, "host each manifest this many times, as <id>_1 ... <id>_N")
        ->check(CLI::Range(1, 1000));
    f->add_option("--world", fleet.world, "world file the bodies share (default: an empty 20 m x 20 m room)");
    f->add_option("--spacing", fleet.spacing, "metres between the robots on the grid they start on")
        ->check(CLI::Range(0.05, 100.0));
    f->add_option("-t,--duration", fleet.duration, "seconds to run (0: until interrupted)")->check(CLI::Range(0.0, kMaxDuration));
    f->add_option("--time-step", fleet.time_step, "control period, s")->check(CLI::Range(kMinTimeStep, kMaxTimeStep));
    f->add_option("--seed", fleet.seed, "seed of the simulator's random sources");
    f->add_flag("--sim-bridge", fleet.sim_bridge,
                "the bodies are comutar sim-server's on the domain (rt/<robot>/odom, scan, cmd_vel), the clock rt/clock; "
                "--world is then the map (default: rt/map)");
    f->add_option("--script", fleet.script,
                  "scenario file: its script's steps for these robots (admit, activate, release) run at their times")
        ->check(CLI::ExistingFile);
    add_domain(f);
    f->get_option("--security")
        ->description("DDS Security: the folder of the robots' identities (DIR of `comutar security init`), each robot's in "
                      "DIR/<robot id> and on a participant of its own (default: $COMUTAR_SECURITY)");
    on(f, [this] { return comutar::cli::fleet(common, domain, fleet); });
  }

  void add_task_commands(CLI::App& app) {
    auto* d = app.add_subcommand("dispatcher", "the task service: take tasks at run time, store them, auction and supervise them");
    d->add_option("--store", dispatcher.store, "SQLite file of tasks and their history (created when missing)")->required();
    d->add_option("--id", dispatcher.id, "this dispatcher's name on the domain");
    d->add_option("--fail-after", dispatcher.fail_after, "seconds a task may go untaken before it fails (0: never)")
        ->check(CLI::NonNegativeNumber);
    d->add_option("--give-up-after", dispatcher.give_up_after, "seconds without progress before a robot gives a task up (default 30; 0: never)")
        ->check(CLI::NonNegativeNumber);
    d->add_option("--stale-after", dispatcher.stale_after, "seconds a coalition member may stay silent before it counts as stopped")
        ->check(CLI::PositiveNumber);
    d->add_option("--holder-lease", dispatcher.holder_lease,
                  "fencing: seconds (wall clock) a holder keeps a task whose reports go unacknowledged, and that the "
                  "task waits before it is awarded again (default 2; 0: no leases; docs/auction.md)")
        ->check(CLI::Range(0.0, 60.0));
    d->add_option("--min-progress", dispatcher.min_progress, "what counts as progress within --give-up-after (0 to 1)")
        ->check(CLI::Range(0.0, 1.0));
    d->add_flag("--no-multitask{false}", dispatcher.multitask, "a robot running a task does not bid for another");
    d->add_flag("--sim-clock", dispatcher.sim_clock,
                "mission time is the simulator's, heard on rt/clock (ROS 2's /clock), not the wall clock");
    d->add_flag("--quiet-steps", dispatcher.quiet_steps, "do not log each stored step (the store and the task table have them)");
    d->add_option("--http", dispatcher.http_port, "serve the HTTP/JSON API and the dashboard on this port (0: any free one)")
        ->check(CLI::Range(0, 65535));
    d->add_option("--http-host", dispatcher.http_host, "address the HTTP API listens on (default 127.0.0.1: this machine only)");
    d->add_option("--http-token", dispatcher.http_token,
                  "a token that submitting and cancelling over HTTP need (Authorization: Bearer TOKEN); without, HTTP is read-only");
    d->add_option("--web", dispatcher.web, "the dashboard's files (default: share/comutar/web)")->check(CLI::ExistingDirectory);
    d->add_option("--world", dispatcher.world, "a world file (the simulator's format) to draw on the dashboard's map")
        ->check(CLI::ExistingFile);
    d->add_option("--priority", dispatcher.priority, "among standby dispatchers, the highest takes over first");
    d->add_option("--lease", dispatcher.lease, "seconds of silence after which a dispatcher counts as gone")
        ->check(CLI::PositiveNumber);
    d->add_option("--expect", dispatcher.expect,
                  "robots to hear on the market before announcing anything (repeatable, or comma-separated), "
                  "waited for up to --expect-wait seconds")
        ->delimiter(',');
    d->add_option("--expect-wait", dispatcher.expect_wait, "seconds to wait at most for the --expect robots (default 10)")
        ->check(CLI::NonNegativeNumber);
    add_domain(d);
    on(d, [this] { return comutar::cli::dispatcher(domain, dispatcher); });
    auto* t = app.add_subcommand("task", "submit, list, show and cancel the tasks of a dispatcher");
    t->require_subcommand(1);
    auto* sub = t->add_subcommand("submit", "store a task with the dispatcher; prints its id once stored");
    sub->add_option("kind", task.kind, "task kind, e.g. transport")->required();
    sub->add_option("-p,--param", task.params, "task parameter name=value (repeatable)");
    sub->add_option("--id", task.id, "task id (default: the dispatcher names it)");
    sub->add_option("--at", task.at, "mission time (s) to insert it at; earlier means now")->check(CLI::NonNegativeNumber);
    on(sub, with_task_wait(add_domain(sub), task_submit));
    auto* ls = t->add_subcommand("list", "every task with its state, coalition and progress");
    ls->add_flag("--json", task.json, "print a JSON array");
    on(ls, with_task_wait(add_domain(ls), task_list));
    auto* sh = t->add_subcommand("show", "one task: its state history with times, coalition, progress, reasons");
    sh->add_option("id", task.id, "task id")->required();
    sh->add_flag("--json", task.json, "print a JSON object");
    on(sh, with_task_wait(add_domain(sh), task_show));
    auto* c = t->add_subcommand("cancel", "stop a task: its robots stop its actions and release their resources");
    c->add_option("id", task.id, "task id")->required();
    on(c, with_task_wait(add_domain(c), task_cancel));
  }

  void add_security_commands(CLI::App& app) {
    auto* s = app.add_subcommand("security", "DDS Security: certificates, roles and signed permissions (docs/security.md)");
    s->require_subcommand(1);
    auto* init = s->add_subcommand("init", "create a CA (or use the one in DIR) and issue each participant's identity folder");
    init->add_option("dir", security.dir, "folder of the CA; each participant's identity goes to DIR/NAME")->required();
    init->add_option("-p,--participant", security.participants,
                     "NAME:ROLE, roles dispatcher, robot, monitor, operator, simulator (repeatable, or comma-separated); "
                     "a robot whose body is in another ROS 2 namespace: NAME:robot:NAMESPACE (its --namespace)")
        ->required()
        ->delimiter(',');
    init->add_option("--days", security.days, "validity of the certificates and permissions, days (default 365)");
    on(init, [this] { return security_init(security); });
    auto* revoke = s->add_subcommand("revoke", "revoke participants' certificates: DIR/crl.pem, copied into every identity folder");
    revoke->add_option("dir", revocation.dir, "folder of the CA (of `comutar security init`)")->required();
    revoke->add_option("name", revocation.names, "participants whose certificate is revoked")->required();
    revoke->add_option("--days", revocation.days, "days until the list must be signed again (default 365)");
    on(revoke, [this] { return security_revoke(revocation); });
  }

  void add_sim_commands(CLI::App& app) {
    auto* ss = app.add_subcommand("sim-server", "run a scenario's world and bodies on DDS for robots started with --sim-bridge");
    ss->add_option("scenario", server.scenario, "scenario JSON file (world and robot placements)")->required();
    ss->add_option("--speed", server.speed, "simulated seconds per wall-clock second")->check(kSpeeds);
    ss->add_option("-t,--duration", server.duration, "seconds of simulated time (default: the scenario's)")
        ->check(CLI::Range(0.0, kMaxDuration));
    ss->add_option("--seed", server.seed, "seed of the simulator's random sources");
    add_domain(ss);
    auto* sm = app.add_subcommand("sim", "run a scenario embedded on the simulator; log it and draw its figures");
    sm->add_option("scenario", sim.scenarios,
                   "scenario JSON file (with a world); several: each runs into OUT/<file name> and "
                   "OUT/comparison.png compares their task progress")
        ->required();
    sm->add_option("-o,--out", sim.out, "folder for trajectory.csv, progress.csv and the PNG figures");
    sm->add_option("--seed", sim.seed, "seed of the simulator's random sources");
    sm->add_flag("--no-images", sim.no_images, "write the logs only");
    sm->add_flag("--processes", sim.processes,
                 "one process per robot (comutar robot --sim-bridge, started here), the simulator in this one");
    sm->add_option("--speed", sim.speed, "with --processes: simulated seconds per wall-clock second")->check(kSpeeds);
    sm->add_option("--robots-per-process", sim.robots_per_process,
                   "with --processes: host up to this many robots in one process (comutar fleet: one DDS participant, one each under --security); "
                   "a robot that leaves before the end, or joins late, has a process of its own")
        ->check(CLI::Range(1, 1000));
    sm->add_option("--restart-after", sim.restart_after,
                   "with --processes: start a robot process that died (crash, kill) again this many simulated "
                   "seconds later, as a service manager would (default 0: never)")
        ->check(CLI::NonNegativeNumber);
    sm->add_option("--holder-lease", sim.holder_lease,
                   "with --processes: the dispatcher's --holder-lease (fencing, wall-clock seconds; default 2; 0: none)")
        ->check(CLI::Range(0.0, 60.0));
    sm->add_option("--http", sim.http_port, "with --processes: the dispatcher serves its HTTP API and dashboard on this port")
        ->check(CLI::Range(0, 65535));
    sm->add_option("--http-host", sim.http_host, "with --processes: the address it listens on (default 127.0.0.1)");
    sm->add_option("--http-token", sim.http_token, "with --processes: the token submitting and cancelling over HTTP need");
    add_domain(sm);
    ss->add_option("-o,--out", server.out, "record the run: logs and figures in this folder");
    ss->add_flag("--no-images{false}", server.images, "with -o: write the logs only");
    on(sm, [this] { return simulate(common, domain, sim); });
    on(ss, [this] { return sim_server(domain, server); });
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"comutar: multi-robot task allocation and coordination"};
  app.require_subcommand(1);
  app.set_version_flag("--version", comutar::version_line(), "print the version and the plugin ABI, and exit");
  Cli cli;
  cli.common.executable = argv[0];
  cli.argc = argc;
  cli.argv = argv;
  app.add_option("-P,--plugin-path", cli.common.plugin_paths, "folder to search for plugins (repeatable)");
  app.add_flag("--trust-plugin-paths", cli.common.trust_plugin_paths,
               "let manifests load plugins by file path and from absolute folders (code their authors chose)");
  app.add_option("--step-timeout", cli.common.step_timeout,
                 "seconds a plugin's step() may run before the process says so and ends, leaving its DDS domain (0: no limit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cli.add_manifest_commands(app);
  cli.add_domain_commands(app);
  cli.add_robot_command(app);
  cli.add_fleet_command(app);
  cli.add_sim_commands(app);
  cli.add_task_commands(app);
  cli.add_security_commands(app);
  // Exit codes: 0 done; 1 the command ran and failed (it says why); 2 the command line is wrong.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints the help, or the error and how to get help
    return code == 0 ? 0 : 2;
  }
  comutar::PluginWatch::report_faults();  // a plugin's crash or exit() is never silent
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // and what was said before it is in the log
  for (const auto& [cmd, run] : cli.commands) {
    if (cmd->parsed()) return run();
  }
  return 2;  // unreachable: a subcommand is required
}
