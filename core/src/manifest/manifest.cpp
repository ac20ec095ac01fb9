#include "manifest/manifest.hpp"
#include "model/format.hpp"
#include "model/input_file.hpp"
#include "model/names.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace comutar {
namespace {

using nlohmann::json;

const char* json_type(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "an integer";
    case json::value_t::number_float: return "a number";
    default: return "a value";
  }
}

// Reads JSON into structs, recording every problem instead of stopping at the first.
class Reader {
 public:
  Reader(std::vector<ManifestIssue>& errors, std::string file) : errors_(errors), file_(std::move(file)) {}

  void error(const std::string& path, const std::string& message) {
    errors_.push_back({file_, path.empty() ? "/" : path, message});
  }

  bool expect_object(const json& j, const std::string& path) {
    if (j.is_object()) return true;
    error(path, std::string("expected an object, got ") + json_type(j));
    return false;
  }

  void only_keys(const json& j, const std::string& path, std::initializer_list<const char*> allowed) {
    for (const auto& [key, value] : j.items()) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        error(path + "/" + key, "unknown key (allowed: " + list + ")");
      }
    }
  }

  std::optional<std::string> text(const json& obj, const char* key, const std::string& path, bool required) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) error(path + "/" + key, "is required");
      return std::nullopt;
    }
    if (!it->is_string()) {
      error(path + "/" + key, std::string("expected a string, got ") + json_type(*it));
      return std::nullopt;
    }
    return it->get<std::string>();
  }

  std::optional<std::string> identifier(const json& obj, const char* key, const std::string& path, bool required) {
    auto s = text(obj, key, path, required);
    if (!s) return s;
    if (s->empty()) {
      error(path + "/" + key, "must not be empty");
      return std::nullopt;
    }
    for (char c : *s) {
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) {
        error(path + "/" + key, "'" + *s + "' may only contain letters, digits, '_' and '-'");
        return std::nullopt;
      }
    }
    return s;
  }

  // An identifier that becomes a DDS topic token (rt/<robot>/<instance>/<port>): ROS 2's rules.
  std::optional<std::string> ros2_name(const json& obj, const char* key, const std::string& path, bool required,
                                       const char* what) {
    auto s = text(obj, key, path, required);
    if (!s) return s;
    if (Status ok = check_ros2_token(what, *s); !ok.ok()) {
      error(path + "/" + key, ok.message());
      return std::nullopt;
    }
    return s;
  }

  // A finite number, optionally bounded below (strictly with `positive`).
  std::optional<double> number(const json& obj, const char* key, const std::string& path, bool required,
                               bool positive = false, bool non_negative = false) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) error(path + "/" + key, "is required");
      return std::nullopt;
    }
    return number_value(*it, path + "/" + key, positive, non_negative);
  }

  std::optional<double> number_value(const json& v, const std::string& path, bool positive, bool non_negative) {
    if (!v.is_number()) {
      // JSON has no NaN; writers that emit it produce a string or null.
      error(path, std::string("expected a number, got ") + json_type(v));
      return std::nullopt;
    }
    const double d = v.get<double>();
    if (!std::isfinite(d)) {
      error(path, "is not a finite number");
      return std::nullopt;
    }
    if (positive && d <= 0) {
      error(path, format_number(d) + " must be positive");
      return std::nullopt;
    }
    if (non_negative && d < 0) {
      error(path, format_number(d) + " must not be negative");
      return std::nullopt;
    }
    return d;
  }

  std::vector<std::string> strings(const json& obj, const char* key, const std::string& path) {
    std::vector<std::string> out;
    auto it = obj.find(key);
    if (it == obj.end()) return out;
    if (!it->is_array()) {
      error(path + "/" + key, std::string("expected an array, got ") + json_type(*it));
      return out;
    }
    for (std::size_t i = 0; i < it->size(); ++i) {
      const json& v = (*it)[i];
      if (!v.is_string() || v.get<std::string>().empty()) {
        error(path + "/" + key + "/" + std::to_string(i), "expected a non-empty string");
      } else {
        out.push_back(v.get<std::string>());
      }
    }
    return out;
  }

  std::map<std::string, ParamValue, std::less<>> params(const json& obj, const std::string& path) {
    std::map<std::string, ParamValue, std::less<>> out;
    auto it = obj.find("params");
    if (it == obj.end()) return out;
    if (!expect_object(*it, path + "/params")) return out;
    for (const auto& [key, v] : it->items()) {
      const std::string p = path + "/params/" + key;
      if (v.is_boolean()) {
        out[key] = v.get<bool>();
      } else if (v.is_number_integer()) {
        out[key] = v.get<std::int64_t>();
      } else if (v.is_number_float()) {
        out[key] = v.get<double>();
      } else if (v.is_string()) {
        out[key] = v.get<std::string>();
      } else {
        error(p, std::string("a parameter must be a boolean, number or string, got ") + json_type(v));
      }
    }
    return out;
  }

  // Calls fn(member, member_path, index) for each object of the array at `key`: nothing when the
  // key is absent; an error when it is not an array, or for each member that is not an object.
  template <class Fn>
  void each_object(const json& obj, const char* key, const std::string& path, Fn&& fn) {
    auto it = obj.find(key);
    if (it == obj.end()) return;
    const std::string array_path = path + "/" + key;
    if (!it->is_array()) {
      error(array_path, std::string("expected an array, got ") + json_type(*it));
      return;
    }
    for (std::size_t i = 0; i < it->size(); ++i) {
      const std::string p = array_path + "/" + std::to_string(i);
      const json& member = (*it)[i];
      if (!expect_object(member, p)) continue;
      fn(member, p, i);
    }
  }

  std::vector<ResourceSpec> resources(const json& obj, const char* key, const std::string& path) {
    std::vector<ResourceSpec> out;
    auto it = obj.find(key);
    if (it == obj.end()) return out;
    const std::string rp = path + "/" + key;
    if (!expect_object(*it, rp)) return out;
    for (const auto& [name, spec] : it->items()) {
      const std::string p = rp + "/" + name;
      if (!expect_object(spec, p)) continue;
      only_keys(spec, p, {"kind", "capacity", "description"});
      ResourceSpec r;
      r.name = name;
      r.kind = text(spec, "kind", p, false).value_or(name);
      r.capacity = number(spec, "capacity", p, false, false, true);
      if (spec.contains("description")) (void)text(spec, "description", p, false);
      out.push_back(std::move(r));
    }
    return out;
  }

 private:
  std::vector<ManifestIssue>& errors_;
  std::string file_;
};

std::optional<json> parse_json(const std::string& text, std::vector<ManifestIssue>& errors, const std::string& file) {
  auto j = parse_json_input(text);
  if (j) return std::move(*j);
  const std::string& why = j.error().message();  // "<pointer>: <what>"
  const auto colon = why.find(": ");
  errors.push_back({file, why.substr(0, colon), colon == std::string::npos ? why : why.substr(colon + 2)});
  return std::nullopt;
}

Result<std::string> read_file(const std::filesystem::path& file) { return read_input_file(file); }

void read_robot(Reader& r, const json& j, RobotManifest& m) {
  if (!r.expect_object(j, "")) return;
  r.only_keys(j, "", {"id", "description", "kinematics", "footprint", "resources", "plugin_paths", "plugins", "actions"});
  m.id = r.ros2_name(j, "id", "", true, "robot id").value_or("");
  m.description = r.text(j, "description", "", false).value_or("");

  if (auto it = j.find("kinematics"); it != j.end() && r.expect_object(*it, "/kinematics")) {
    r.only_keys(*it, "/kinematics", {"model", "max_linear_velocity", "max_angular_velocity",
                                     "max_linear_acceleration", "max_angular_acceleration", "max_push_force"});
    KinematicsSpec& k = m.kinematics;
    k.model = r.text(*it, "model", "/kinematics", false).value_or(k.model);
    if (k.model != "differential_drive" && k.model != "unicycle") {
      r.error("/kinematics/model", "'" + k.model + "' is not a known model (differential_drive, unicycle)");
    }
    k.max_linear_velocity = r.number(*it, "max_linear_velocity", "/kinematics", false, true).value_or(k.max_linear_velocity);
    k.max_angular_velocity = r.number(*it, "max_angular_velocity", "/kinematics", false, true).value_or(k.max_angular_velocity);
    k.max_linear_acceleration = r.number(*it, "max_linear_acceleration", "/kinematics", false, true).value_or(k.max_linear_acceleration);
    k.max_angular_acceleration = r.number(*it, "max_angular_acceleration", "/kinematics", false, true).value_or(k.max_angular_acceleration);
    k.max_push_force = r.number(*it, "max_push_force", "/kinematics", false).value_or(k.max_push_force);
    if (k.max_push_force < 0) r.error("/kinematics/max_push_force", "must not be negative");
  }
  if (auto it = j.find("footprint"); it != j.end() && r.expect_object(*it, "/footprint")) {
    FootprintSpec& f = m.footprint;
    f.shape = r.text(*it, "shape", "/footprint", true).value_or("circle");
    if (f.shape == "circle") {
      r.only_keys(*it, "/footprint", {"shape", "radius"});
      f.radius = r.number(*it, "radius", "/footprint", true, true).value_or(f.radius);
    } else if (f.shape == "rectangle") {
      r.only_keys(*it, "/footprint", {"shape", "length", "width"});
      f.length = r.number(*it, "length", "/footprint", true, true).value_or(0.0);
      f.width = r.number(*it, "width", "/footprint", true, true).value_or(0.0);
    } else {
      r.error("/footprint/shape", "'" + f.shape + "' is not a known shape (circle, rectangle)");
    }
  }
  m.resources = r.resources(j, "resources", "");
  m.plugin_paths = r.strings(j, "plugin_paths", "");
  m.plugins = r.strings(j, "plugins", "");

  std::set<std::string> names;
  r.each_object(j, "actions", "", [&](const json& a, const std::string& p, std::size_t) {
    r.only_keys(a, p, {"name", "action", "params"});
    ActionInstanceSpec spec;
    spec.action = r.identifier(a, "action", p, true).value_or("");
    spec.name = r.ros2_name(a, "name", p, false, "action instance name").value_or(spec.action);
    if (!a.contains("name") && !spec.action.empty()) {  // the instance is named after its action
      if (Status ok = check_ros2_token("action instance name", spec.action); !ok.ok()) {
        r.error(p + "/action", ok.message() + " (give the instance a \"name\")");
      }
    }
    if (!spec.name.empty() && !names.insert(spec.name).second) {
      r.error(p + "/name", "duplicate action instance name '" + spec.name + "'");
    }
    spec.params = r.params(a, p);
    m.actions.push_back(std::move(spec));
  });
}

std::string issues_text(const std::vector<ManifestIssue>& errors) {
  std::string out;
  for (const auto& e : errors) out += e.to_string() + "\n";
  return out;
}

}  // namespace

const char* to_string(ScriptOp op) noexcept {
  switch (op) {
    case ScriptOp::kAdmit: return "admit";
    case ScriptOp::kActivate: return "activate";
    case ScriptOp::kRelease: return "release";
  }
  return "?";
}

std::string ManifestIssue::to_string() const {
  return (file.empty() ? std::string() : file + ": ") + path + ": " + message;
}

std::string issues_on_one_line(const std::vector<ManifestIssue>& issues) {
  std::string out;
  for (const auto& e : issues) out += (out.empty() ? "" : "; ") + e.to_string();
  return out;
}

template <class T>
std::string ManifestResult<T>::error_text() const {
  return issues_text(errors);
}
template struct ManifestResult<RobotManifest>;
template struct ManifestResult<ScenarioManifest>;
template struct ManifestResult<std::vector<TaskEntry>>;

ManifestResult<RobotManifest> parse_robot_manifest(const std::string& json_text, const std::filesystem::path& source) {
  ManifestResult<RobotManifest> out;
  auto j = parse_json(json_text, out.errors, source.string());
  if (!j) return out;
  Reader r(out.errors, source.string());
  RobotManifest m;
  m.source = source;
  read_robot(r, *j, m);
  if (out.errors.empty()) out.value = std::move(m);
  return out;
}

ManifestResult<RobotManifest> load_robot_manifest(const std::filesystem::path& file) {
  auto text = read_file(file);
  if (!text) return {std::nullopt, {{file.string(), "/", text.error().message()}}};
  return parse_robot_manifest(*text, file);
}

namespace {

TaskEntry read_task(Reader& r, const json& tj, const std::string& p, bool id_required) {
  r.only_keys(tj, p, {"id", "kind", "at", "params"});
  TaskEntry t;
  t.id = r.identifier(tj, "id", p, id_required).value_or("");
  t.kind = r.identifier(tj, "kind", p, true).value_or("");
  t.at = r.number(tj, "at", p, false, false, true).value_or(0.0);
  t.params = r.params(tj, p);
  return t;
}

// A manifest's "tasks": id, kind, insertion time, parameters; ids unique.
void read_tasks(Reader& r, const json& j, std::vector<TaskEntry>& tasks) {
  std::set<std::string> ids;
  r.each_object(j, "tasks", "", [&](const json& tj, const std::string& p, std::size_t) {
    TaskEntry t = read_task(r, tj, p, true);
    if (!t.id.empty() && !ids.insert(t.id).second) r.error(p + "/id", "duplicate task id '" + t.id + "'");
    tasks.push_back(std::move(t));
  });
}

void read_supervision(Reader& r, const json& j, SupervisionSpec& sv) {
  auto it = j.find("supervision");
  if (it == j.end() || !r.expect_object(*it, "/supervision")) return;
  r.only_keys(*it, "/supervision", {"multitask", "stale_after", "give_up_after", "min_progress", "fail_after"});
  if (auto m = it->find("multitask"); m != it->end()) {
    if (m->is_boolean()) {
      sv.multitask = m->get<bool>();
    } else {
      r.error("/supervision/multitask", "expected a boolean");
    }
  }
  sv.stale_after = r.number(*it, "stale_after", "/supervision", false, true).value_or(sv.stale_after);
  sv.give_up_after = r.number(*it, "give_up_after", "/supervision", false, false, true).value_or(sv.give_up_after);
  sv.min_progress = r.number(*it, "min_progress", "/supervision", false, false, true).value_or(sv.min_progress);
  sv.fail_after = r.number(*it, "fail_after", "/supervision", false, false, true).value_or(sv.fail_after);
}

void read_faults(Reader& r, const json& j, std::vector<FaultEntry>& faults) {
  r.each_object(j, "faults", "", [&](const json& fj, const std::string& p, std::size_t) {
    r.only_keys(fj, p, {"at", "robot", "halt"});
    FaultEntry f;
    f.at = r.number(fj, "at", p, true, false, true).value_or(0.0);
    f.robot = r.identifier(fj, "robot", p, true).value_or("");
    f.halt = r.text(fj, "halt", p, true).value_or("");
    if (!f.halt.empty() && f.halt != "laser") r.error(p + "/halt", "'" + f.halt + "' cannot be halted (laser)");
    faults.push_back(std::move(f));
  });
}

// One /robots entry: where and when, and its robot manifest (read relative to the scenario).
RobotPlacement read_placement(Reader& r, const json& rj, const std::string& p, std::size_t i,
                              const std::filesystem::path& dir, std::vector<ManifestIssue>& errors) {
  r.only_keys(rj, p, {"manifest", "pose", "join_at", "leave_at"});
  RobotPlacement place;
  place.manifest = r.text(rj, "manifest", p, true).value_or("");
  place.join_at = r.number(rj, "join_at", p, false, false, true).value_or(0.0);
  if (rj.contains("leave_at")) {
    place.leave_at = r.number(rj, "leave_at", p, false, false, true);
    if (place.leave_at && *place.leave_at <= place.join_at) r.error(p + "/leave_at", "must come after join_at");
  }
  if (auto pose = rj.find("pose"); pose != rj.end()) {
    if (!pose->is_array() || pose->size() != 3) {
      r.error(p + "/pose", "expected [x, y, theta]");
    } else {
      auto x = r.number_value((*pose)[0], p + "/pose/0", false, false);
      auto y = r.number_value((*pose)[1], p + "/pose/1", false, false);
      auto th = r.number_value((*pose)[2], p + "/pose/2", false, false);
      if (x && y && th) place.pose = Pose2D{*x, *y, *th};
    }
  }
  if (place.manifest.empty()) return place;
  const std::filesystem::path robot_file =
      std::filesystem::path(place.manifest).is_absolute() ? std::filesystem::path(place.manifest) : dir / place.manifest;
  auto robot = load_robot_manifest(robot_file);
  if (!robot.ok()) {
    for (auto& e : robot.errors) {
      e.message = "(robot " + std::to_string(i) + ") " + e.message;
      errors.push_back(std::move(e));
    }
  } else {
    place.robot = std::move(*robot.value);
  }
  return place;
}

void read_robots(Reader& r, const json& j, const std::filesystem::path& dir, ScenarioManifest& s,
                 std::set<std::string>& robot_ids, std::vector<ManifestIssue>& errors) {
  if (!j.contains("robots")) {
    r.error("/robots", "is required");
    return;
  }
  r.each_object(j, "robots", "", [&](const json& rj, const std::string& p, std::size_t i) {
    RobotPlacement place = read_placement(r, rj, p, i, dir, errors);
    if (!place.robot.id.empty() && !robot_ids.insert(place.robot.id).second) {
      r.error(p + "/manifest", "robot id '" + place.robot.id + "' appears twice");
    }
    s.robots.push_back(std::move(place));
  });
}

void read_script(Reader& r, const json& j, const std::set<std::string>& robot_ids, std::vector<ScriptStep>& script) {
  r.each_object(j, "script", "", [&](const json& sj, const std::string& p, std::size_t) {
    r.only_keys(sj, p, {"at", "robot", "admit", "activate", "release"});
    ScriptStep step;
    step.at = r.number(sj, "at", p, false, false, true).value_or(0.0);
    step.robot = r.identifier(sj, "robot", p, true).value_or("");
    const int ops = static_cast<int>(sj.contains("admit")) + static_cast<int>(sj.contains("activate")) +
                    static_cast<int>(sj.contains("release"));
    if (ops != 1) {
      r.error(p, "needs exactly one of 'admit', 'activate' or 'release'");
    } else {
      step.op = sj.contains("admit") ? ScriptOp::kAdmit : sj.contains("activate") ? ScriptOp::kActivate : ScriptOp::kRelease;
      step.action = r.identifier(sj, to_string(step.op), p, true).value_or("");
    }
    if (!step.robot.empty() && robot_ids.count(step.robot) == 0 && !robot_ids.empty()) {
      r.error(p + "/robot", "no robot '" + step.robot + "' in /robots");
    }
    script.push_back(std::move(step));
  });
}

}  // namespace

ManifestResult<ScenarioManifest> parse_scenario_manifest(const std::string& json_text,
                                                         const std::filesystem::path& source) {
  ManifestResult<ScenarioManifest> out;
  const std::string file = source.string();
  auto parsed = parse_json(json_text, out.errors, file);
  if (!parsed) return out;
  const json& j = *parsed;
  Reader r(out.errors, file);
  ScenarioManifest s;
  s.source = source;
  if (!r.expect_object(j, "")) return out;
  r.only_keys(j, "", {"name", "description", "world", "duration", "time_step", "environment", "robots", "tasks",
                      "allocation", "supervision", "faults", "script"});
  read_supervision(r, j, s.supervision);
  read_faults(r, j, s.faults);
  if (auto a = r.text(j, "allocation", "", false)) {
    s.allocation = *a;
    if (s.allocation != "script" && s.allocation != "auction") {
      r.error("/allocation", "'" + s.allocation + "' is not an allocation (script, auction)");
    }
  }
  s.name = r.identifier(j, "name", "", true).value_or("");
  s.description = r.text(j, "description", "", false).value_or("");
  s.world = r.text(j, "world", "", false).value_or("");
  if (auto d = r.number(j, "duration", "", false, true)) {
    s.duration = *d;
    if (*d > kMaxDuration) r.error("/duration", format_number(*d) + " s is more than " + format_fixed(kMaxDuration, 0) + " s (30 days)");
  }
  if (auto dt = r.number(j, "time_step", "", false, true)) {
    s.time_step = *dt;
    if (*dt < kMinTimeStep || *dt > kMaxTimeStep) {
      r.error("/time_step", format_number(*dt) + " s is outside [" + format_number(kMinTimeStep) + ", " +
                                format_number(kMaxTimeStep) + "] s");
    }
  }
  if (auto it = j.find("environment"); it != j.end() && r.expect_object(*it, "/environment")) {
    r.only_keys(*it, "/environment", {"resources"});
    s.environment = r.resources(*it, "resources", "/environment");
  }
  const std::filesystem::path dir = source.empty() ? std::filesystem::path(".") : source.parent_path();
  std::set<std::string> robot_ids;
  read_robots(r, j, dir, s, robot_ids, out.errors);
  read_tasks(r, j, s.tasks);
  read_script(r, j, robot_ids, s.script);
  if (out.errors.empty()) out.value = std::move(s);
  return out;
}

ManifestResult<ScenarioManifest> load_scenario_manifest(const std::filesystem::path& file) {
  auto text = read_file(file);
  if (!text) return {std::nullopt, {{file.string(), "/", text.error().message()}}};
  return parse_scenario_manifest(*text, file);
}

ManifestResult<TaskEntry> parse_task_entry(const std::string& json_text, bool id_required) {
  ManifestResult<TaskEntry> out;
  auto parsed = parse_json(json_text, out.errors, "");
  if (!parsed) return out;
  Reader r(out.errors, "");
  if (!r.expect_object(*parsed, "")) return out;
  TaskEntry t = read_task(r, *parsed, "", id_required);
  if (out.errors.empty()) out.value = std::move(t);
  return out;
}

Result<std::pair<std::string, ParamValue>> parse_param_assignment(const std::string& p) {
  const auto eq = p.find('=');
  if (eq == std::string::npos || eq == 0) {
    return Error(ErrorCode::kInvalidArgument, "parameter '" + p + "' is not name=value");
  }
  std::string name = p.substr(0, eq), text = p.substr(eq + 1);
  char* end = nullptr;
  const double number = std::strtod(text.c_str(), &end);
  if (text == "true" || text == "false") return std::pair<std::string, ParamValue>{name, text == "true"};
  if (!text.empty() && end != nullptr && *end == '\0') {
    if (text.find_first_of(".eEnN") == std::string::npos) {
      return std::pair<std::string, ParamValue>{name, static_cast<std::int64_t>(std::llround(number))};
    }
    if (std::isfinite(number)) return std::pair<std::string, ParamValue>{name, number};
  }
  return std::pair<std::string, ParamValue>{name, text};
}

ManifestResult<std::vector<TaskEntry>> load_tasks(const std::filesystem::path& file) {
  auto text = read_file(file);
  if (!text) return {std::nullopt, {{file.string(), "/", text.error().message()}}};
  ManifestResult<std::vector<TaskEntry>> out;
  auto parsed = parse_json(*text, out.errors, file.string());
  if (!parsed) return out;
  if (parsed->is_object() && parsed->contains("robots")) {  // a whole scenario
    auto scenario = parse_scenario_manifest(*text, file);
    out.errors = std::move(scenario.errors);
    if (scenario.value) out.value = std::move(scenario.value->tasks);
    return out;
  }
  Reader r(out.errors, file.string());
  if (!r.expect_object(*parsed, "")) return out;
  r.only_keys(*parsed, "", {"tasks"});
  if (!parsed->contains("tasks")) r.error("/tasks", "is required");
  std::vector<TaskEntry> tasks;
  read_tasks(r, *parsed, tasks);
  if (out.errors.empty()) out.value = std::move(tasks);
  return out;
}

namespace {

// "no loaded plugin provides action 'patroll' (loaded: localize, patrol; did you mean 'patrol'?)"
std::string unknown_action(const std::string& action, const Catalog& catalog) {
  std::vector<std::string> loaded;
  for (const ActionFactory* f : catalog.actions()) loaded.push_back(f->manifest.name);
  std::sort(loaded.begin(), loaded.end());
  std::string text = "no loaded plugin provides action '" + action + "' (loaded: " + join_names(loaded);
  if (loaded.empty()) text += ": the manifest lists no plugin that loaded";
  if (auto near = nearest_name(action, loaded)) text += "; did you mean '" + *near + "'?";
  return text + ")";
}

}  // namespace

std::vector<ManifestIssue> check_against_catalog(const RobotManifest& robot, const Catalog& catalog) {
  std::vector<ManifestIssue> errors;
  Reader r(errors, robot.source.string());
  for (const ResourceSpec& res : robot.resources) {
    const std::string p = "/resources/" + res.name;
    auto kind = catalog.kinds().find(res.kind);
    if (!kind) {
      std::string known;
      for (const auto& n : catalog.kinds().names()) known += (known.empty() ? "" : ", ") + n;
      r.error(p + "/kind", "unknown resource kind '" + res.kind + "' (known: " + known + ")");
      continue;
    }
    auto cap = kind->capacity_from(res.capacity);
    if (!cap) r.error(p + (res.capacity ? "/capacity" : ""), cap.error().message());
  }
  for (std::size_t i = 0; i < robot.actions.size(); ++i) {
    const ActionInstanceSpec& a = robot.actions[i];
    const std::string p = "/actions/" + std::to_string(i);
    const ActionFactory* f = catalog.find_action(a.action);
    if (f == nullptr) {
      r.error(p + "/action", unknown_action(a.action, catalog));
      continue;
    }
    for (const auto& [name, value] : a.params) {
      const ParamSpec* spec = f->manifest.find_param(name);
      if (spec == nullptr) {
        std::string known;
        for (const auto& ps : f->manifest.params) known += (known.empty() ? "" : ", ") + ps.name;
        r.error(p + "/params/" + name, "'" + a.action + "' has no parameter '" + name + "' (parameters: " +
                                           (known.empty() ? std::string("none") : known) + ")");
        continue;
      }
      Status s = spec->check(value);
      if (!s.ok()) r.error(p + "/params/" + name, s.message());
    }
    for (const ConstraintDecl& c : f->manifest.constraints) {
      if (c.owner != ResourceOwner::kSelf) continue;
      const ResourceSpec* res = nullptr;
      for (const auto& rs : robot.resources) {
        if (rs.name == c.resource) res = &rs;
      }
      if (res == nullptr) {
        r.error(p, "'" + a.action + "' constrains resource '" + c.resource + "' (" + c.kind + ") but robot '" +
                       robot.id + "' declares no such resource");
      } else if (res->kind != c.kind) {
        r.error(p, "'" + a.action + "' constrains '" + c.resource + "' as kind " + c.kind + " but robot '" +
                       robot.id + "' declares it as kind " + res->kind);
      }
    }
  }
  return errors;
}

std::vector<ManifestIssue> untrusted_plugin_paths(const RobotManifest& robot, const PluginLoader& loader) {
  std::vector<ManifestIssue> issues;
  if (loader.trusts_manifest_paths()) return issues;
  const std::string file = robot.source.string();
  constexpr const char* kHow = "a manifest names its plugins, found on the plugin path (-P, relative plugin_paths, "
                               "$COMUTAR_PLUGIN_PATH); pass --trust-plugin-paths to load code from where it says";
  for (std::size_t i = 0; i < robot.plugins.size(); ++i) {
    const std::string& p = robot.plugins[i];
    if (p.find('/') != std::string::npos || std::filesystem::path(p).extension() == ".so") {
      issues.push_back({file, "/plugins/" + std::to_string(i), "'" + p + "' is a file path: " + kHow});
    }
  }
  for (std::size_t i = 0; i < robot.plugin_paths.size(); ++i) {
    if (std::filesystem::path(robot.plugin_paths[i]).is_absolute()) {
      issues.push_back({file, "/plugin_paths/" + std::to_string(i), "'" + robot.plugin_paths[i] + "' is an absolute folder: " + kHow});
    }
  }
  return issues;
}

std::vector<std::filesystem::path> plugin_search_paths(const RobotManifest& robot) {
  std::vector<std::filesystem::path> out;
  const auto dir = robot.source.empty() ? std::filesystem::current_path() : robot.source.parent_path();
  for (const auto& p : robot.plugin_paths) {
    std::filesystem::path path(p);
    out.push_back(path.is_absolute() ? path : std::filesystem::absolute(dir / path).lexically_normal());
  }
  return out;
}

std::string detect_manifest_kind(const std::string& json_text) {
  const json j = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return "";
  if (j.contains("robots")) return "scenario";
  if (j.contains("id")) return "robot";
  return "";
}

}  // namespace comutar
