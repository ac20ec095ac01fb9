// Manifests: every error reported with its JSON path; unknown keys are errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "manifest/manifest.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

const char* kGoodRobot = R"({
  "id": "r1",
  "description": "a test robot",
  "kinematics": {"model": "differential_drive", "max_linear_velocity": 0.6, "max_angular_velocity": 2.0},
  "footprint": {"shape": "circle", "radius": 0.25},
  "resources": {
    "bandwidth": {"kind": "bandwidth", "capacity": 100},
    "cpu": {"capacity": 2},
    "position": {"kind": "position"}
  },
  "plugins": ["read_laser"],
  "actions": [
    {"name": "laser", "action": "read_laser", "params": {"rate_hz": 10, "beams": 720}},
    {"action": "localize"}
  ]
})";

bool has_issue(const std::vector<ManifestIssue>& issues, const std::string& path, const std::string& text = "") {
  return std::any_of(issues.begin(), issues.end(), [&](const ManifestIssue& i) {
    return i.path == path && i.message.find(text) != std::string::npos;
  });
}

std::string dump(const std::vector<ManifestIssue>& issues) {
  std::string s;
  for (const auto& i : issues) s += i.to_string() + "\n";
  return s;
}

TEST(RobotManifest, ParsesIntoPlainStructs) {
  auto r = parse_robot_manifest(kGoodRobot);
  ASSERT_TRUE(r.ok()) << r.error_text();
  const RobotManifest& m = *r.value;
  EXPECT_EQ(m.id, "r1");
  EXPECT_DOUBLE_EQ(m.kinematics.max_linear_velocity, 0.6);
  EXPECT_DOUBLE_EQ(m.kinematics.max_linear_acceleration, KinematicsSpec{}.max_linear_acceleration) << "defaults";
  EXPECT_DOUBLE_EQ(m.footprint.radius, 0.25);
  ASSERT_EQ(m.resources.size(), 3u);
  auto cpu = std::find_if(m.resources.begin(), m.resources.end(), [](auto& x) { return x.name == "cpu"; });
  EXPECT_EQ(cpu->kind, "cpu") << "kind defaults to the resource name";
  ASSERT_EQ(m.actions.size(), 2u);
  EXPECT_EQ(m.actions[1].name, "localize") << "instance name defaults to the action";
  EXPECT_EQ(std::get<std::int64_t>(m.actions[0].params.at("beams")), 720);
}

TEST(RobotManifest, MalformedJsonIsOneClearError) {
  auto r = parse_robot_manifest(R"({"id": "r1", "actions": [)");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].message.find("malformed JSON"), std::string::npos);
  EXPECT_FALSE(parse_robot_manifest("[1, 2]").ok());
  EXPECT_FALSE(parse_robot_manifest(R"({"id": "r1", "resources": {"cpu": {"capacity": NaN}}})").ok());
}

TEST(RobotManifest, CollectsEveryErrorWithItsPath) {
  auto r = parse_robot_manifest(R"({
    "id": 7,
    "colour": "red",
    "kinematics": {"max_linear_velocity": -1, "wheel": 3},
    "footprint": {"shape": "hexagon"},
    "resources": {"bandwidth": {"capacity": -5}, "cpu": {"capacity": "NaN"}, "energy": {"capacity": 10, "volts": 12}},
    "plugins": ["ok", 3],
    "actions": [
      {"action": "read_laser", "params": {"rate_hz": [1]}},
      {"name": "x", "action": "localize"},
      {"name": "x", "action": "localize", "speed": 1},
      "not an object"
    ]
  })");
  ASSERT_FALSE(r.ok());
  const auto& e = r.errors;
  EXPECT_TRUE(has_issue(e, "/id", "expected a string")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/colour", "unknown key")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/kinematics/max_linear_velocity", "must be positive")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/kinematics/wheel", "unknown key")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/footprint/shape", "hexagon")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/resources/bandwidth/capacity", "negative")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/resources/cpu/capacity", "expected a number")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/resources/energy/volts", "unknown key")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/plugins/1")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/actions/0/params/rate_hz", "boolean, number or string")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/actions/2/name", "duplicate")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/actions/2/speed", "unknown key")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/actions/3", "expected an object")) << dump(e);
  EXPECT_GE(e.size(), 13u) << dump(e);
}

TEST(RobotManifest, RequiredFieldsAndIdentifiers) {
  auto r = parse_robot_manifest(R"({"actions": [{"name": "a b", "action": ""}]})");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(has_issue(r.errors, "/id", "is required")) << dump(r.errors);
  EXPECT_TRUE(has_issue(r.errors, "/actions/0/action", "must not be empty")) << dump(r.errors);
  EXPECT_TRUE(has_issue(r.errors, "/actions/0/name", "not allowed in a ROS 2 name")) << dump(r.errors);
}

// Robot ids and instance names become DDS topic tokens (rt/<robot>/<instance>/<port>): ROS 2's
// rules, with the rule broken named.
TEST(RobotManifest, RobotAndInstanceNamesFollowRos2Rules) {
  auto r = parse_robot_manifest(R"({"id": "robot-1", "actions": [{"name": "2nd", "action": "localize"},
    {"action": "read-laser"}, {"name": "a__b", "action": "localize"}]})");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(has_issue(r.errors, "/id", "robot id 'robot-1': '-' is not allowed in a ROS 2 name")) << dump(r.errors);
  EXPECT_TRUE(has_issue(r.errors, "/actions/0/name", "must not start with a digit")) << dump(r.errors);
  EXPECT_TRUE(has_issue(r.errors, "/actions/1/action", "give the instance a \"name\"")) << dump(r.errors);
  EXPECT_TRUE(has_issue(r.errors, "/actions/2/name", "must not contain \"__\"")) << dump(r.errors);
  EXPECT_TRUE(parse_robot_manifest(R"({"id": "robot_1", "actions": [{"name": "laser", "action": "read-laser"}]})").ok());
}

TEST(RobotManifest, MissingFileIsAClearError) {
  auto r = load_robot_manifest("/nonexistent/robot.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.errors[0].message.find("cannot open"), std::string::npos);
}

TEST(RobotManifest, CheckedAgainstWhatPluginsDeclare) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(test::plugin_file("comutar_read_laser")).ok());
  auto r = parse_robot_manifest(R"({
    "id": "r1",
    "resources": {"bandwidth": {"capacity": 100}, "cpu": {"kind": "gpu", "capacity": 1}, "position": {"capacity": 3}},
    "actions": [
      {"name": "laser", "action": "read_laser", "params": {"rate_hz": 500, "beams": 10.5, "colour": "red"}},
      {"name": "ghost", "action": "teleport"}
    ]
  })");
  ASSERT_TRUE(r.ok()) << r.error_text();
  auto e = check_against_catalog(*r.value, catalog);
  EXPECT_TRUE(has_issue(e, "/actions/0/params/rate_hz", "500 outside [0.1, 200]")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/actions/0/params/beams", "expected an integer")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/actions/0/params/colour", "has no parameter 'colour'")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/actions/1/action", "teleport")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/resources/cpu/kind", "unknown resource kind 'gpu'")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/resources/position/capacity", "takes no capacity")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/actions/0", "constrains resource 'energy'")) << dump(e);
}

TEST(ScenarioManifest, LoadsTheDemoScenarioAndItsRobots) {
  auto s = load_scenario_manifest(test::source_path("scenarios/admission_demo/scenario.json"));
  ASSERT_TRUE(s.ok()) << s.error_text();
  EXPECT_EQ(s.value->robots.size(), 2u);
  EXPECT_FALSE(s.value->script.empty());
  EXPECT_EQ(s.value->robots[0].robot.id, "r1");
}

TEST(ScenarioManifest, ReportsErrorsInsideReferencedRobotsAndScript) {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("comutar_manifest_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "bad_robot.json") << R"({"id": "r9", "resources": {"cpu": {"capacity": -1}}})";
  std::ofstream(dir / "scenario.json") << R"({
    "name": "s",
    "robots": [{"manifest": "bad_robot.json", "pose": [0, 0]}, {"manifest": "missing.json"}],
    "tasks": [{"id": "t", "kind": "survey", "at": -3}, {"id": "t", "kind": "survey"}],
    "script": [{"robot": "r1", "admit": "a", "release": "b"}],
    "allocation": "lottery",
    "weather": "rain"
  })";
  auto s = load_scenario_manifest(dir / "scenario.json");
  ASSERT_FALSE(s.ok());
  const auto& e = s.errors;
  EXPECT_TRUE(has_issue(e, "/resources/cpu/capacity", "negative")) << dump(e);
  EXPECT_TRUE(std::any_of(e.begin(), e.end(), [](auto& i) { return i.file.find("bad_robot.json") != std::string::npos; }))
      << "errors inside a robot file name that file\n" << dump(e);
  EXPECT_TRUE(has_issue(e, "/", "cannot open")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/robots/0/pose", "[x, y, theta]")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/tasks/0/at", "must not be negative")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/tasks/1/id", "duplicate task id")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/script/0", "exactly one of")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/weather", "unknown key")) << dump(e);
  EXPECT_TRUE(has_issue(e, "/allocation", "not an allocation")) << dump(e);
  fs::remove_all(dir);
}

TEST(TasksFile, ReadsAScenariosTasksOrAFileOfTasksOnly) {
  namespace fs = std::filesystem;
  auto of_scenario = load_tasks(test::source_path("scenarios/box_push/fault.json"));
  ASSERT_TRUE(of_scenario.ok()) << of_scenario.error_text();
  ASSERT_EQ(of_scenario.value->size(), 2u);
  EXPECT_EQ((*of_scenario.value)[1].id, "push_right");
  fs::path dir = fs::temp_directory_path() / ("comutar_tasks_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "tasks.json") << R"({"tasks": [{"id": "a", "kind": "transport", "params": {"trips": 2}}]})";
  auto only = load_tasks(dir / "tasks.json");
  ASSERT_TRUE(only.ok()) << only.error_text();
  ASSERT_EQ(only.value->size(), 1u);
  EXPECT_EQ(std::get<std::int64_t>(only.value->front().params.at("trips")), 2);
  std::ofstream(dir / "bad.json") << R"({"tasks": [{"id": "a"}, {"id": "a", "kind": "x"}], "robot": 1})";
  auto bad = load_tasks(dir / "bad.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(has_issue(bad.errors, "/tasks/0/kind", "required")) << dump(bad.errors);
  EXPECT_TRUE(has_issue(bad.errors, "/tasks/1/id", "duplicate task id")) << dump(bad.errors);
  EXPECT_TRUE(has_issue(bad.errors, "/robot", "unknown key")) << dump(bad.errors);
  std::ofstream(dir / "none.json") << R"({})";
  EXPECT_TRUE(has_issue(load_tasks(dir / "none.json").errors, "/tasks", "required"));
  EXPECT_FALSE(load_tasks(dir / "missing.json").ok());
  fs::remove_all(dir);
}

TEST(DetectManifestKind, TellsRobotsFromScenarios) {
  EXPECT_EQ(detect_manifest_kind(kGoodRobot), "robot");
  EXPECT_EQ(detect_manifest_kind(R"({"name": "s", "robots": []})"), "scenario");
  EXPECT_EQ(detect_manifest_kind("nonsense"), "");
}

}  // namespace
}  // namespace comutar

namespace comutar {
namespace {

// The C++ parser and the published JSON Schemas agree on what is malformed.
TEST(ManifestSchemas, ParserRejectsWhatTheSchemaRejects) {
  namespace fs = std::filesystem;
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(test::source_path("test/data/schema_invalid"))) {
    const fs::path& p = entry.path();
    if (p.filename().string().find("_world") != std::string::npos) continue;  // worlds: sim_test
    std::ifstream in(p);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool ok = detect_manifest_kind(text) == "scenario" ? parse_scenario_manifest(text, p).ok()
                                                             : parse_robot_manifest(text, p).ok();
    EXPECT_FALSE(ok) << p;
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

}  // namespace
}  // namespace comutar

namespace comutar {
namespace {

// A manifest loads plugins by name from the plugin path; a file path or an absolute folder is
// code its author chose, refused unless the loader trusts manifest paths.
TEST(RobotManifest, PluginsByPathOrFromAbsoluteFoldersNeedTrust) {
  auto r = parse_robot_manifest(
      R"({"id": "r1", "plugins": ["comutar_localize", "/tmp/evil/libx.so", "lib/y.so", "z.so"],
          "plugin_paths": ["plugins", "/opt/evil"], "actions": []})");
  ASSERT_TRUE(r.ok());
  Catalog catalog;
  PluginLoader loader(catalog);
  const auto issues = untrusted_plugin_paths(*r.value, loader);
  ASSERT_EQ(issues.size(), 4u);
  EXPECT_EQ(issues[0].path, "/plugins/1");
  EXPECT_NE(issues[0].message.find("'/tmp/evil/libx.so' is a file path"), std::string::npos);
  EXPECT_NE(issues[0].message.find("--trust-plugin-paths"), std::string::npos);
  EXPECT_EQ(issues[1].path, "/plugins/2");
  EXPECT_EQ(issues[2].path, "/plugins/3");
  EXPECT_EQ(issues[3].path, "/plugin_paths/1");
  loader.trust_manifest_paths(true);
  EXPECT_TRUE(untrusted_plugin_paths(*r.value, loader).empty());
}

}  // namespace
}  // namespace comutar
