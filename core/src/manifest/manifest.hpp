// Robot and scenario manifests (JSON) parsed into plain structs. Validation collects every
// error with its JSON path; unknown keys are errors; parameters are checked against the
// declarations of the plugins that provide each action.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "plugin/catalog.hpp"
#include "plugin/plugin_loader.hpp"
#include "comutar/action.hpp"
#include "comutar/types.hpp"

namespace comutar {

// What a scenario's clock may be: a control period from 1 ms to 1 s, a run of at most 30 days
// (a time step of 5e-324 s or a duration of 1e12 s would never end).
inline constexpr double kMinTimeStep = 0.001;
inline constexpr double kMaxTimeStep = 1.0;
inline constexpr double kMaxDuration = 30 * 86400.0;

struct ManifestIssue {
  std::string file;  // empty for in-memory JSON
  std::string path;  // JSON pointer, e.g. "/actions/2/params/max_speed"
  std::string message;
  std::string to_string() const;
};
// Every issue on one line, "; " between them (a reply, an HTTP error).
std::string issues_on_one_line(const std::vector<ManifestIssue>& issues);

// A parser's outcome: the value, or every issue found (a parser reports them all, each with its
// JSON path, so a user fixes a file in one go). This is the one place errors are a list; at the
// boundary to the rest of the code, result() makes it a Result like any other.
template <class T>
struct ManifestResult {
  std::optional<T> value;  // set only when there are no errors
  std::vector<ManifestIssue> errors;
  bool ok() const { return value.has_value() && errors.empty(); }
  std::string error_text() const;  // one issue per line
  // The value, or one kInvalidArgument error whose message lists every issue (one per line).
  Result<T> result() && {
    if (ok()) return std::move(*value);
    std::string text = error_text();
    if (!text.empty() && text.back() == '\n') text.pop_back();
    return Error(ErrorCode::kInvalidArgument, text);
  }
};

struct KinematicsSpec {
  std::string model = "differential_drive";
  double max_linear_velocity = 0.5;        // m/s
  double max_angular_velocity = 1.5;       // rad/s
  double max_linear_acceleration = 1.0;    // m/s^2
  double max_angular_acceleration = 3.0;   // rad/s^2
  double max_push_force = 20.0;            // N, against a movable box
};

struct FootprintSpec {
  std::string shape = "circle";  // "circle" or "rectangle"
  double radius = 0.2;           // circle
  double length = 0.0;           // rectangle, along the robot's x axis
  double width = 0.0;
};

struct ResourceSpec {
  std::string name;
  std::string kind;
  std::optional<double> capacity;
};

struct ActionInstanceSpec {
  std::string name;    // instance name, unique on the robot
  std::string action;  // action type, e.g. "read_laser"
  std::map<std::string, ParamValue, std::less<>> params;
};

struct RobotManifest {
  std::string id;
  std::string description;
  KinematicsSpec kinematics;
  FootprintSpec footprint;
  std::vector<ResourceSpec> resources;
  std::vector<std::string> plugin_paths;  // resolved against the manifest's folder
  std::vector<std::string> plugins;
  std::vector<ActionInstanceSpec> actions;
  std::filesystem::path source;  // the file it came from, if any
};

struct RobotPlacement {
  std::string manifest;  // as written
  std::optional<Pose2D> pose;
  double join_at = 0.0;             // s: when it joins the auctions (its body is in the world all along)
  std::optional<double> leave_at;   // s: when it stops cleanly, releasing its tasks
  RobotManifest robot;
};

struct TaskEntry {
  std::string id;
  std::string kind;
  double at = 0.0;  // insertion time, s
  std::map<std::string, ParamValue, std::less<>> params;
};

enum class ScriptOp { kAdmit, kActivate, kRelease };

struct ScriptStep {
  double at = 0.0;
  std::string robot;
  ScriptOp op = ScriptOp::kAdmit;
  std::string action;  // instance name on that robot
};
const char* to_string(ScriptOp op) noexcept;

// A fault injected into the simulator (experiments): a robot's laser halts at `at`.
struct FaultEntry {
  double at = 0.0;
  std::string robot;
  std::string halt;  // the device: "laser"
};

// How the runtime watches allocated tasks (paper §III-E).
struct SupervisionSpec {
  bool multitask = true;       // false: a robot running a task does not bid (previous work, run (a))
  double stale_after = 1.0;    // s a coalition member may stay silent before it counts as stopped
  // s without progress before the task is given up (and re-auctioned without its holder); 0:
  // never. On by default: a holder wedged against a robot that does not move, or starved of a
  // feed that never arrives, otherwise keeps its task silently until the run ends.
  double give_up_after = 30.0;
  double min_progress = 0.005; // what counts as progress in that window
  double fail_after = 0.0;     // s a task may stay announced with nobody taking it before it fails; 0: never
};

struct ScenarioManifest {
  std::string name;
  std::string description;
  std::string world;  // reference to a world file (the simulator's; may be empty)
  double duration = 60.0;
  double time_step = 0.1;
  std::vector<ResourceSpec> environment;  // resources of l = 0
  std::vector<RobotPlacement> robots;
  std::vector<TaskEntry> tasks;
  // How tasks find their robots: "script" (the script activates actions) or "auction" (each
  // task is auctioned at its insertion time, Alg. 1).
  std::string allocation = "script";
  SupervisionSpec supervision;
  std::vector<FaultEntry> faults;
  std::vector<ScriptStep> script;
  std::filesystem::path source;
};

// Structure only: types, ranges of the manifest's own fields, unknown keys, references.
ManifestResult<RobotManifest> parse_robot_manifest(const std::string& json_text, const std::filesystem::path& source = {});
ManifestResult<RobotManifest> load_robot_manifest(const std::filesystem::path& file);
// Also loads every robot manifest the scenario references (relative to the scenario's folder).
ManifestResult<ScenarioManifest> parse_scenario_manifest(const std::string& json_text,
                                                         const std::filesystem::path& source = {});
ManifestResult<ScenarioManifest> load_scenario_manifest(const std::filesystem::path& file);
// The "tasks" of a scenario, or of a file that holds only {"tasks": [...]} (comutar announce --tasks).
ManifestResult<std::vector<TaskEntry>> load_tasks(const std::filesystem::path& file);
// One task as a scenario's "tasks" entry, {"id", "kind", "at", "params"}, on its own (the task
// service's submissions); paths are the entry's own ("/params/goal_x"). Without `id_required`
// the id may be left out (the service names the task).
ManifestResult<TaskEntry> parse_task_entry(const std::string& json_text, bool id_required = true);
// A command line's task parameter "name=value": true/false, an integer, a number, else text.
Result<std::pair<std::string, ParamValue>> parse_param_assignment(const std::string& text);

// Against what the plugins declare: known action types, parameters by name, type and range,
// resource kinds, and that every resource an action constrains on its own robot exists.
std::vector<ManifestIssue> check_against_catalog(const RobotManifest& robot, const Catalog& catalog);

// A manifest's plugins named by a file path ("/tmp/x.so", "lib/x.so") and its absolute
// plugin_paths: code its author chose, from anywhere. Issues (with their JSON paths) unless
// `loader` trusts manifest paths; nothing of the manifest's may be loaded when there are some.
std::vector<ManifestIssue> untrusted_plugin_paths(const RobotManifest& robot, const PluginLoader& loader);

// Plugin search folders of a manifest, absolute (relative entries are taken from its folder).
std::vector<std::filesystem::path> plugin_search_paths(const RobotManifest& robot);

// Which kind of manifest a JSON document looks like: "robot", "scenario", or "" if neither.
std::string detect_manifest_kind(const std::string& json_text);

}  // namespace comutar
