// The comutar command line: each command fills a plain struct and calls the core, one file per
// command (<name>_command.cpp); main.cpp maps the command line onto the structs.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "comutar/information_type.hpp"
#include "dataplane/data_plane.hpp"
#include "manifest/manifest.hpp"
#include "simhost/sim_server.hpp"

namespace comutar {
class PluginLoader;
}

namespace comutar::cli {

struct CommonOptions {
  std::vector<std::string> plugin_paths;  // --plugin-path, tried before $COMUTAR_PLUGIN_PATH
  std::filesystem::path executable;       // argv[0], to find the plugins installed beside it
  bool trust_plugin_paths = false;        // --trust-plugin-paths: manifests may load plugins by path
  double step_timeout = 10.0;             // --step-timeout: s a plugin's step() may run (PluginWatch)
};

struct ValidateOptions {
  std::filesystem::path manifest;
};

struct PluginInfoOptions {
  std::string plugin;  // a path or a name looked up in the search paths
};

struct DemoOptions {
  std::filesystem::path scenario;
};

struct ExplainOptions {
  std::string query;
  double producer_rate_hz = 0.0;  // to show downsampling; 0 = unknown
  double sensor_range = 8.0;      // for the position demand
};

struct DomainOptions {
  int domain = 0;
  double wait = 2.0;  // seconds to listen for robots or answers
  DataPlaneOptions::Transport transport = DataPlaneOptions::Transport::kDefault;  // --transport
  std::string security;  // --security DIR/NAME, or $COMUTAR_SECURITY: DDS Security with that identity
};

struct EchoOptions {
  std::string query;
  std::size_t count = 0;  // stop after this many samples; 0 = until the query's duration ends
};

struct AnnounceOptions {
  std::string kind;                 // the task kind, e.g. transport
  std::string id;                   // the task id (default: cli-<pid>)
  std::vector<std::string> params;  // name=value; numbers, true/false, or text
  double window = 1.0;              // s the announcement stays open
  std::filesystem::path tasks_file; // instead of kind/id/params: these tasks, in one joint round
  std::size_t robots = 0;           // wait for this many robots (0: until discovery settles)
};

struct RobotOptions {
  std::filesystem::path manifest;
  std::filesystem::path world;          // empty: an empty 20 m x 20 m room
  std::vector<double> pose{0, 0, 0};    // start pose in the world
  std::vector<std::string> activate;    // action instances to start
  double duration = 0;                  // s of the robot's clock from its start; 0 = until interrupted
  double time_step = 0.05;              // s
  unsigned seed = 1;
  std::string query;                    // optional: query another robot and print what arrives
  std::string devices = "sim";          // sim: simulated here; ros2: behind ROS 2 topics (docs/ros2.md)
  std::string ros_namespace;            // --devices ros2: the topics' namespace; empty: the robot's id
  bool use_sim_time = false;            // --devices ros2: the clock is rt/clock, not the system's
  bool sim_bridge = false;              // `comutar sim-server`'s body: --devices ros2 --use-sim-time
  std::filesystem::path script;         // a scenario whose script steps for this robot run here
};

// The plugins installed beside the executable (build tree or install tree), or empty.
std::filesystem::path shipped_plugin_dir(const CommonOptions& common);
// Adds that folder to the search.
void add_shipped_plugin_path(PluginLoader& loader, const CommonOptions& common);
// A robot manifest read (every error, one per line) and its plugins loaded into `loader`'s
// catalog from the plugin path; a plugin named by path needs --trust-plugin-paths.
Result<RobotManifest> load_robot_with_plugins(const std::filesystem::path& file, const CommonOptions& common,
                                              PluginLoader& loader);
// Search order: --plugin-path, the manifest's plugin_paths (added later), $COMUTAR_PLUGIN_PATH,
// then the plugins shipped with this executable; this adds the first.
void add_search_paths(PluginLoader& loader, const CommonOptions& common);
// "error: <file>: <path>: <message>" on stderr, one line each.
void print_issues(const std::vector<ManifestIssue>& issues);
// Under --security, the name of its identity (what this participant must call itself on the
// market); `otherwise` without it. An unusable identity folder is an error.
Result<std::string> name_on_market(const DomainOptions& d, const std::string& otherwise);
// Leaves the domain (DataPlane::leave_now) from the watchdog's thread, waiting at most `seconds`:
// a DDS callback waiting for the stuck control thread would hold it forever, and then peers wait
// out the lease. `who` ("the robot's") is said.
void leave_within(DataPlane& plane, double seconds, const std::string& who);
// A participant on the domain for a command-line tool.
Result<std::unique_ptr<DataPlane>> open_plane(const DomainOptions& d, const InformationTypeRegistry& types,
                                              const std::string& name);

// `comutar dispatcher`: the task service (docs/dispatcher.md).
struct DispatcherCommandOptions {
  std::filesystem::path store;  // the SQLite file; created when missing
  std::string id = "dispatcher";
  double fail_after = 0.0;      // s a task may go untaken before it fails; 0: never
  double give_up_after = 30.0;  // s without progress before its holder gives it up; 0: never
  double stale_after = 1.0;     // s a coalition member may stay silent before it counts as stopped
  double min_progress = 0.005;  // what counts as progress within give_up_after
  bool multitask = true;
  bool sim_clock = false;       // mission time is the simulator's (rt/clock), not the wall clock
  bool quiet_steps = false;     // the stored steps are not logged one by one
  int priority = 0;             // among standbys, the highest takes over first
  double lease = 1.0;           // s without a beat after which a dispatcher counts as gone
  int http_port = -1;           // serve the HTTP API on this port (0: any free one); -1: none
  std::string http_host = "127.0.0.1";
  std::string http_token;       // needed to submit and cancel over HTTP; empty: read-only
  std::filesystem::path web;    // the dashboard's files; empty: the installed (or source) ones
  std::filesystem::path world;  // drawn on the dashboard's map; empty: none
  std::vector<std::string> expect;  // robots to hear before supervising (up to expect_wait s)
  double expect_wait = 10.0;
  double holder_lease = kDefaultHolderLease;  // s a holder keeps a task unacknowledged (fencing); 0: no leases
};
int dispatcher(const DomainOptions& domain, const DispatcherCommandOptions& options);

// `comutar task submit|list|show|cancel`.
struct TaskCommandOptions {
  std::string kind;                 // submit
  std::vector<std::string> params;  // submit: name=value
  std::string id;                   // submit (optional), show, cancel
  double at = 0.0;                  // submit: mission time to insert it at
  bool json = false;                // list, show
};
int task_submit(const DomainOptions& domain, const TaskCommandOptions& options);
int task_list(const DomainOptions& domain, const TaskCommandOptions& options);
int task_show(const DomainOptions& domain, const TaskCommandOptions& options);
int task_cancel(const DomainOptions& domain, const TaskCommandOptions& options);

struct SimOptions {
  std::vector<std::filesystem::path> scenarios;  // several: each into out/<name>, and a comparison
  std::filesystem::path out;
  unsigned seed = 1;
  bool no_images = false;
  // One process per robot, the simulator in this one (a sim-server that starts the robots).
  bool processes = false;
  double speed = 2.0;  // simulated seconds per wall-clock second, with `processes`
  double restart_after = 0.0;  // with `processes`: restart a robot process that died (s simulated; 0 never)
  std::size_t robots_per_process = 1;  // with `processes`: robots hosted by one process (`comutar fleet`)
  std::optional<double> holder_lease;  // with `processes`: the dispatcher's --holder-lease (s wall clock; 0 none)
  int http_port = -1;                  // with `processes`: the dispatcher's --http (its dashboard); -1: none
  std::string http_host = "127.0.0.1";
  std::string http_token;
};
int simulate(const CommonOptions& common, const DomainOptions& domain, const SimOptions& options);
using simhost::SimServerOptions;
int sim_server(const DomainOptions& domain, const SimServerOptions& options);

// `comutar security init DIR --participant NAME:ROLE...`.
struct SecurityInitOptions {
  std::filesystem::path dir;
  std::vector<std::string> participants;  // NAME:ROLE
  int days = 365;
};
int security_init(const SecurityInitOptions& options);
struct SecurityRevokeOptions {
  std::filesystem::path dir;
  std::vector<std::string> names;
  int days = 365;
};
int security_revoke(const SecurityRevokeOptions& options);

int validate(const CommonOptions& common, const ValidateOptions& options);
int robot(const CommonOptions& common, const DomainOptions& domain, const RobotOptions& options);

// `comutar fleet MANIFEST...`: many robots in this process on one DDS participant (docs/fleet.md).
struct FleetCommandOptions {
  std::vector<std::filesystem::path> manifests;
  std::size_t copies = 1;          // --copies: each manifest this many times, ids <id>_1..<id>_N
  std::filesystem::path world;     // empty: an empty 20 m x 20 m room
  double duration = 0;             // s of simulated time; 0 = until interrupted
  double time_step = 0.05;         // s
  double spacing = 1.0;            // m between robots on the grid they start on
  unsigned seed = 1;
  bool sim_bridge = false;         // the bodies are `comutar sim-server`'s, the clock rt/clock
  std::filesystem::path script;    // a scenario whose script's steps for these robots run at their times
};
int fleet(const CommonOptions& common, const DomainOptions& domain, const FleetCommandOptions& options);
// `robot --restarts N`: runs the command line again, without --restarts, in a child process, and
// starts it again when a plugin's fault ends it (apps/comutar/supervise.cpp).
int supervise(int argc, char** argv, unsigned restarts);
// In a robot process a supervisor started: tells it, at exit(), that the end went through exit().
void report_end_to_supervisor();
int explain(const ExplainOptions& options);
int robots(const DomainOptions& domain);
int echo(const DomainOptions& domain, const EchoOptions& options);
int announce(const DomainOptions& domain, const AnnounceOptions& options);
int plugin_info(const CommonOptions& common, const PluginInfoOptions& options);
int demo(const CommonOptions& common, const DemoOptions& options);

}  // namespace comutar::cli
