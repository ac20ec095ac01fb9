// The comutar command line as a user runs it: real process, real plugins, real files.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "test_support.hpp"

namespace {

struct CliRun {
  int code = -1;
  std::string out;  // stdout and stderr together
};

// `env`: assignments put before the command ("NAME=value").
CliRun run_cli(const std::string& args, const std::string& env = "") {
  CliRun r;
  const std::string cmd = (env.empty() ? "" : env + " ") + std::string(COMUTAR_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p) != nullptr) r.out += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

using comutar::test::source_path;

TEST(Cli, ValidatesTheDemoScenario) {
  CliRun r = run_cli("validate " + source_path("scenarios/admission_demo/scenario.json"));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ok: scenario admission_demo"), std::string::npos) << r.out;
}

TEST(Cli, ValidateReportsEveryErrorWithItsPath) {
  CliRun r = run_cli("validate " + source_path("test/data/valid/bad_params_robot.json"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("/actions/0/params/rate_hz: 500 outside [0.1, 200]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("/actions/1/params/min_points"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("/actions/2/action"), std::string::npos) << r.out;
}

TEST(Cli, ValidateNamesAMissingPlugin) {
  CliRun r = run_cli("validate " + source_path("test/data/valid/missing_plugin_robot.json"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("plugin 'comutar_teleport' not found"), std::string::npos) << r.out;
}

// A misspelt action: the error lists what the plugins provide and suggests the nearest name.
TEST(Cli, ValidateSuggestsTheNearestActionName) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("comutar_typo_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "r.json") << R"({"id": "r1", "resources": {"cpu": {"capacity": 1}, "bandwidth": {"capacity": 10}},
    "plugins": ["comutar_localize"], "actions": [{"name": "where", "action": "localise"}]})";
  CliRun r = run_cli("validate " + (dir / "r.json").string());
  fs::remove_all(dir);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("/actions/0/action: no loaded plugin provides action 'localise' (loaded: localize; did you "
                       "mean 'localize'?)"),
            std::string::npos)
      << r.out;
}

// validate runs what sim would refuse at start: every action's configure, every task's kind and
// parameters against the actions that accomplish it; sim refuses the same scenario, starting
// nothing.
TEST(Cli, ValidateRunsWhatSimWouldRefuseAtStart) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("comutar_runnable_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(source_path("scenarios/transport_survey/world.json"), dir / "world.json");
  fs::copy_file(source_path("scenarios/transport_survey/r1.json"), dir / "r1.json");
  std::ofstream(dir / "flat.json") << R"({"id": "flat", "resources": {"cpu": {"capacity": 1}},
    "plugins": ["comutar_survey"], "actions": [{"name": "survey", "action": "survey", "params": {"x0": 3, "x1": -3}}]})";
  CliRun flat = run_cli("validate " + (dir / "flat.json").string());
  EXPECT_EQ(flat.code, 1) << flat.out;
  EXPECT_NE(flat.out.find("flat.json: /actions/0: survey: the survey area has zero or negative size"), std::string::npos) << flat.out;
  auto scenario = [&](const std::string& task) {
    std::ofstream(dir / "s.json") << R"({"name": "s", "world": "world.json", "duration": 2, "allocation": "auction",
      "robots": [{"manifest": "r1.json", "pose": [-5, 0, 0]}], "tasks": [)" + task + "]}";
    return (dir / "s.json").string();
  };
  const std::vector<std::pair<std::string, std::string>> cases{
      {R"({"id": "t", "kind": "transprot", "at": 0})",
       "/tasks/0/kind: no robot has an action that accomplishes 'transprot' (kinds: avoid-obstacles, survey, transport; "
       "did you mean 'transport'?)"},
      {R"({"id": "t", "kind": "transport", "at": 0, "params": {"tirps": 2}})",
       "/tasks/0/params/tirps: no action that accomplishes 'transport' declares this parameter"},
      {R"({"id": "t", "kind": "transport", "at": 0, "params": {"trips": -1}})",
       "/tasks/0/params: r1/transport: task t: parameter trips: -1 outside"},
      {R"({"id": "t", "kind": "transport", "at": 0, "params": {"producer_x": 5, "consumer_x": 5}})",
       "producer and consumer waypoints are closer than the tolerance"}};
  for (const auto& [task, expected] : cases) {
    const std::string file = scenario(task);
    CliRun v = run_cli("validate " + file);
    EXPECT_EQ(v.code, 1) << task << "\n" << v.out;
    EXPECT_NE(v.out.find(expected), std::string::npos) << task << "\n" << v.out;
    CliRun sim = run_cli("sim " + file + " --no-images -o " + (dir / "out").string());
    EXPECT_EQ(sim.code, 1) << task << "\n" << sim.out;
    EXPECT_NE(sim.out.find(expected), std::string::npos) << task << "\n" << sim.out;
    EXPECT_FALSE(fs::exists(dir / "out" / "trajectory.csv")) << "a refused scenario runs nothing";
  }
  CliRun processes = run_cli("sim " + scenario(cases[1].first) + " --processes -d 214 --no-images");
  EXPECT_EQ(processes.code, 1) << processes.out;
  EXPECT_NE(processes.out.find(cases[1].second), std::string::npos) << processes.out;
  EXPECT_EQ(processes.out.find("started robot"), std::string::npos) << "refused before any robot process" << processes.out;
  CliRun fine = run_cli("validate " + scenario(R"({"id": "t", "kind": "transport", "at": 0, "params": {"trips": 1}})"));
  EXPECT_EQ(fine.code, 0) << fine.out;
  fs::remove_all(dir);
}

TEST(Cli, PluginInfoPrintsTheManifestFromCode) {
  CliRun r = run_cli("plugin-info comutar_read_laser");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"name\": \"read_laser\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"type\": \"range-data\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"resource\": \"bandwidth\""), std::string::npos) << r.out;
  CliRun bad = run_cli("plugin-info " + comutar::test::test_plugin_file("test_abi_mismatch"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("abi_mismatch"), std::string::npos) << bad.out;
}

TEST(Cli, DemoPrintsAdmissionsAndRefusalsWithReasons) {
  CliRun r = run_cli("demo " + source_path("scenarios/admission_demo/scenario.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("= 80 Mb/s ≤ 100 Mb/s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("= 110 Mb/s > 100 Mb/s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("REFUSED"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("= ∅"), std::string::npos) << "a position conflict\n" << r.out;
  EXPECT_NE(r.out.find("bandwidth@r1"), std::string::npos) << "a cross-robot demand\n" << r.out;
}

TEST(Cli, QueryExplainShowsDemandsAndQos) {
  CliRun r = run_cli("query explain \"OBSTACLES,ANY,[0:-1s],[0:2,0:2],15Hz,1cm,20s\" --producer-rate 30");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("reactive, time-extended"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("reliability=best_effort durability=volatile history=keep_last(15)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("downsample="), std::string::npos) << r.out;
  CliRun bad = run_cli("query explain \"OBSTACLES,ANY,[0:-1s],ANY,fast,1cm,20s\"");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("column 27: expected a rate"), std::string::npos) << bad.out;
  CliRun unknown = run_cli("query explain \"SMELL,ANY,ANY,ANY,1Hz,ANY,ONCE\"");
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.out.find("unknown information type 'smell'"), std::string::npos) << unknown.out;
}

TEST(Cli, EchoWithoutProducerSaysSo) {
  CliRun r = run_cli("echo \"RANGE_DATA,ANY,[0:-1s],ANY,5Hz,ANY,1s\" -d 229 -w 0.5");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("no producer on domain 229 answered within 0.5 s"), std::string::npos) << r.out;
}

TEST(Cli, SimRunsTheTransportSurveyScenarioAndDrawsItsFigures) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("comutar_sim_" + std::to_string(::getpid()));
  CliRun r = run_cli("sim " + source_path("scenarios/transport_survey/scenario.json") + " -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  // Deterministic by seed: the robot finishes both tasks it runs at once.
  EXPECT_NE(r.out.find("transport 100%"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("survey 100%"), std::string::npos) << r.out;
  // Every CSV says its columns with their units; the per-robot ones too, as gnuplot comments.
  auto first_line = [&](const char* f) {
    std::ifstream in(out / f);
    std::string line;
    std::getline(in, line);
    return line;
  };
  EXPECT_EQ(first_line("trajectory.csv"), "t_s,robot,x_m,y_m,theta_rad,active,actions");
  EXPECT_EQ(first_line("progress.csv"), "t_s,robot,instance,progress_share");
  EXPECT_EQ(first_line("trajectory_r1.csv").rfind("# t_s,x_m,y_m,active,admissible_share", 0), 0u);
  EXPECT_EQ(first_line("progress_r1_survey.csv"), "# t_s,progress_share");
  // The trajectories figure marks the start and where the tasks are.
  EXPECT_EQ(first_line("starts.dat"), "-5,0,r1");
  std::ifstream marks(out / "marks.dat");
  const std::string m((std::istreambuf_iterator<char>(marks)), std::istreambuf_iterator<char>());
  EXPECT_NE(m.find("-5,0,transport pick"), std::string::npos) << m;
  EXPECT_NE(m.find("5,0,transport drop"), std::string::npos) << m;
  for (const char* f : {"trajectory.csv", "progress.csv", "trajectories.png", "actions.png", "availability.png", "progress.png"}) {
    EXPECT_GT(fs::exists(out / f) ? fs::file_size(out / f) : 0u, 100u) << f;
  }
  fs::remove_all(out);
  // A robot placed inside an obstacle: the error names the placement's path.
  const fs::path bad = fs::temp_directory_path() / ("comutar_bad_sim_" + std::to_string(::getpid()));
  fs::create_directories(bad);
  fs::copy_file(source_path("scenarios/transport_survey/world.json"), bad / "world.json");
  fs::copy_file(source_path("scenarios/transport_survey/r1.json"), bad / "r1.json");
  std::ofstream(bad / "scenario.json") << R"({"name": "bad", "world": "world.json",
    "robots": [{"manifest": "r1.json", "pose": [-1.5, 0.2, 0]}]})";
  CliRun inside = run_cli("sim " + (bad / "scenario.json").string() + " --no-images");
  EXPECT_EQ(inside.code, 1);
  EXPECT_NE(inside.out.find("/robots/0/pose: robot 'r1' starts inside"), std::string::npos) << inside.out;
  fs::remove_all(bad);
  CliRun no_world = run_cli("sim " + source_path("scenarios/admission_demo/scenario.json"));
  EXPECT_EQ(no_world.code, 1);
  EXPECT_NE(no_world.out.find("needs a \"world\""), std::string::npos) << no_world.out;
  // One process per robot needs the auction: a scripted scenario says so and starts nothing.
  CliRun scripted = run_cli("sim " + source_path("scenarios/box_push/scenario.json") + " --processes -d 217 --no-images");
  EXPECT_EQ(scripted.code, 1);
  EXPECT_NE(scripted.out.find("--processes runs scenarios whose tasks are auctioned"), std::string::npos) << scripted.out;
  EXPECT_EQ(scripted.out.find("started robot"), std::string::npos) << scripted.out;
  // A robot whose manifest names a plugin nobody has: the run is refused before any robot process
  // starts, naming the plugin (it used to start, have that process die, and run on without it).
  const fs::path broken = fs::temp_directory_path() / ("comutar_broken_robot_" + std::to_string(::getpid()));
  fs::create_directories(broken);
  fs::copy_file(source_path("scenarios/transport_survey/world.json"), broken / "world.json");
  std::ofstream(broken / "ghost.json") << R"({"id": "ghost", "plugins": ["comutar_no_such_plugin"], "actions": []})";
  std::ofstream(broken / "scenario.json") << R"({"name": "broken", "world": "world.json", "duration": 2,
    "allocation": "auction", "tasks": [{"id": "t", "kind": "transport", "at": 0.1}],
    "robots": [{"manifest": "ghost.json", "pose": [-5, 0, 0]}]})";
  CliRun ghost = run_cli("sim " + (broken / "scenario.json").string() + " --processes --speed 4 -d 216 -w 20 -o " +
                         (broken / "out").string() + " --no-images");
  EXPECT_EQ(ghost.code, 1) << ghost.out;
  EXPECT_NE(ghost.out.find("robot ghost: plugin 'comutar_no_such_plugin' not found"), std::string::npos) << ghost.out;
  EXPECT_EQ(ghost.out.find("started robot"), std::string::npos) << ghost.out;
  fs::remove_all(broken);
}

// The box line of a `comutar sim` summary: "box <id> at (x, y, theta rad), moved d m".
std::optional<std::array<double, 4>> box_result(const std::string& out, const std::string& id) {
  const std::string head = "box " + id + " at (";
  const auto at = out.find(head);
  if (at == std::string::npos) return std::nullopt;
  std::array<double, 4> v{};
  if (std::sscanf(out.c_str() + at + head.size(), "%lf, %lf, %lf rad), moved %lf", &v[0], &v[1], &v[2], &v[3]) != 4) {
    return std::nullopt;
  }
  return v;
}

TEST(Cli, TwoRobotsPushTheLargeBoxToItsGoalOneAloneCannot) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("comutar_box_" + std::to_string(::getpid()));
  CliRun two = run_cli("sim " + source_path("scenarios/box_push/scenario.json") + " -o " + out.string());
  ASSERT_EQ(two.code, 0) << two.out;
  auto box = box_result(two.out, "big");
  ASSERT_TRUE(box.has_value()) << two.out;
  // The box starts at (0, 0) turned 0.08 rad; the goal is (3, 0) at heading 0.
  EXPECT_NEAR((*box)[0], 3.0, 0.1) << two.out;
  EXPECT_NEAR((*box)[1], 0.0, 0.1) << two.out;
  EXPECT_NEAR((*box)[2], 0.0, 5 * M_PI / 180) << two.out;
  EXPECT_NE(two.out.find("left at"), std::string::npos);
  EXPECT_NE(two.out.find("push_box 100%"), std::string::npos) << two.out;
  for (const char* f : {"boxes.csv", "trajectories.png"}) {
    EXPECT_GT(fs::exists(out / f) ? fs::file_size(out / f) : 0u, 100u) << f;
  }
  fs::remove_all(out);
  CliRun one = run_cli("sim " + source_path("scenarios/box_push/alone.json") + " --no-images");
  ASSERT_EQ(one.code, 0) << one.out;
  auto still = box_result(one.out, "big");
  ASSERT_TRUE(still.has_value()) << one.out;
  EXPECT_LT((*still)[3], 0.001) << "20 N against 39 N of friction: " << one.out;
  EXPECT_NE(one.out.find("push_box 0%"), std::string::npos) << one.out;
}

// The total of "all tasks completed: total <t> s", or a negative number.
double total_of(const std::string& out) {
  const auto at = out.find("all tasks completed: total ");
  return at == std::string::npos ? -1.0 : std::atof(out.c_str() + at + 27);
}

TEST(Cli, SequentialMultitaskingAndGiveUpRunsOrderAsInTheirFigure) {
  // Fig. 9: (a) one task after the other, (b) robot 1 runs both at once, (c) as (b) but robot 1
  // gives the survey up and robot 2 finishes the remaining area.
  CliRun a = run_cli("sim " + source_path("scenarios/transport_survey/run_a.json") + " --no-images");
  CliRun b = run_cli("sim " + source_path("scenarios/transport_survey/run_b.json") + " --no-images");
  CliRun c = run_cli("sim " + source_path("scenarios/transport_survey/run_c.json") + " --no-images");
  ASSERT_EQ(a.code, 0) << a.out;
  ASSERT_EQ(b.code, 0) << b.out;
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_NE(a.out.find("auction survey (survey): no bid (r1: not asked)"), std::string::npos)
      << "without multitasking the busy robot does not bid\n" << a.out;
  EXPECT_NE(b.out.find("auction survey (survey): won by r1/survey"), std::string::npos) << b.out;
  EXPECT_NE(c.out.find("task survey: r1 made no progress"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("auction survey (survey): won by r2/survey"), std::string::npos) << c.out;
  const double ta = total_of(a.out), tb = total_of(b.out), tc = total_of(c.out);
  // Several scenarios in one command: each into its own folder, and the comparison figure.
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("comutar_fig9_" + std::to_string(::getpid()));
  CliRun both = run_cli("sim " + source_path("scenarios/box_push/fault.json") + " " +
                        source_path("scenarios/transport_survey/come_and_go.json") + " -o " + out.string());
  ASSERT_EQ(both.code, 0) << both.out;
  EXPECT_NE(both.out.find("== fault"), std::string::npos) << both.out;
  EXPECT_NE(both.out.find("== come_and_go"), std::string::npos) << both.out;
  for (const fs::path& f : {out / "comparison.csv", out / "comparison.png", out / "fault" / "actions.png",
                           out / "come_and_go" / "progress.png"}) {
    EXPECT_GT(fs::exists(f) ? fs::file_size(f) : 0u, 100u) << f;
  }
  fs::remove_all(out);
  ASSERT_GT(ta, 0) << a.out;
  ASSERT_GT(tb, 0) << b.out;
  ASSERT_GT(tc, 0) << c.out;
  EXPECT_LE(tb, 0.85 * ta) << "multitasking saves at least 15%";
  EXPECT_LT(tc, tb) << "handing the rest of the survey to robot 2 saves more";
}

TEST(Cli, ARobotJoinsLaterAndTakesOverTheTasksOfOneThatLeaves) {
  CliRun r = run_cli("sim " + source_path("scenarios/transport_survey/come_and_go.json") + " --no-images");
  ASSERT_EQ(r.code, 0) << r.out;
  // Robot 2 is not in the first auction (it joins at 10 s); robot 1 leaves at 30 s cleanly.
  EXPECT_NE(r.out.find("t=0.1 auction transport (transport): won by r1/transport at cost 31.00, 1 bid(s)"),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t=10.0 robot r2 joined"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t=30.0 robot r1 leaves"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t=30.0 auction transport (transport): won by r2/transport"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("task transport: completed at"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("by r2, allocated 2 time(s)"), std::string::npos) << r.out;
}

TEST(Cli, BoxReachesItsGoalDespiteALaserFailureTheCoalitionReforms) {
  CliRun r = run_cli("sim " + source_path("scenarios/box_push/fault.json") + " --no-images");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("fault: left's laser halted"), std::string::npos) << r.out;
  // Both tasks are due at t=0: one joint round allocates them, each with its robot's whole chain.
  for (const char* side : {"left", "right"}) {
    const auto at = r.out.find(std::string("t=0.0 auction push_") + side);
    ASSERT_NE(at, std::string::npos) << r.out;
    const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_NE(line.find("(a joint round of 2 tasks)"), std::string::npos) << line;
    EXPECT_NE(line.find(std::string(side) + "/laser " + side + "/detect_box"), std::string::npos) << line;
  }
  EXPECT_NE(r.out.find("task push_left: left/laser stopped producing"), std::string::npos) << r.out;
  // Fig. 6: import_data replaces the halted detect_box on the left, export_data starts on the right.
  const auto again = r.out.find("auction push_left (push-box): won by left/push_box", r.out.find("re-forms"));
  ASSERT_NE(again, std::string::npos) << r.out;
  const std::string line = r.out.substr(again, r.out.find('\n', again) - again);
  EXPECT_NE(line.find("left/import_data"), std::string::npos) << line;
  EXPECT_NE(line.find("right/export_data"), std::string::npos) << line;
  EXPECT_EQ(line.find("left/detect_box"), std::string::npos) << line;
  EXPECT_EQ(line.find("left/laser"), std::string::npos) << line;
  auto box = box_result(r.out, "big");
  ASSERT_TRUE(box.has_value()) << r.out;
  EXPECT_NEAR((*box)[0], 3.0, 0.1) << r.out;
  EXPECT_NEAR((*box)[1], 0.0, 0.1) << r.out;
  EXPECT_NEAR((*box)[2], 0.0, 5 * M_PI / 180) << r.out;
  EXPECT_NE(r.out.find("all tasks completed"), std::string::npos) << r.out;
}

// Exit code 2 for every command-line error, CLI11's own included (it would exit 105-109).
// The version, the same from --version and plugin-info (and in every robot's announcement,
// tested with the data plane).
TEST(Cli, VersionIsPrintedAndMatchesPluginInfo) {
  CliRun v = run_cli("--version");
  EXPECT_EQ(v.code, 0) << v.out;
  EXPECT_EQ(v.out, "comutar " COMUTAR_TEST_VERSION " (plugin ABI " + std::to_string(COMUTAR_PLUGIN_ABI_VERSION) + ")\n");
  CliRun info = run_cli("plugin-info comutar_localize");
  EXPECT_NE(info.out.find("\"comutar_version\": \"" COMUTAR_TEST_VERSION "\""), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"abi_version\": " + std::to_string(COMUTAR_PLUGIN_ABI_VERSION)), std::string::npos) << info.out;
}

// A Fast DDS XML profile that is missing or broken fails every DDS command (Fast DDS alone logs
// it and runs on without it, exit 0).
TEST(Cli, AMissingOrBrokenFastDdsProfileIsAnError) {
  CliRun missing = run_cli("robots -d 5 -w 0.1", "FASTRTPS_DEFAULT_PROFILES_FILE=/nonexistent/fleet.xml");
  EXPECT_EQ(missing.code, 1) << missing.out;
  EXPECT_NE(missing.out.find("error: FASTRTPS_DEFAULT_PROFILES_FILE=/nonexistent/fleet.xml: no such Fast DDS XML "
                             "profiles file"),
            std::string::npos)
      << missing.out;
  const std::string broken = std::filesystem::temp_directory_path() / ("comutar_broken_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(broken) << "<profiles><participant";
  CliRun bad = run_cli("robot " + source_path("scenarios/nearest/sw.json") + " -t 1 -d 5",
                       "FASTRTPS_DEFAULT_PROFILES_FILE=" + broken);
  std::filesystem::remove(broken);
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find(broken + ": not a valid Fast DDS XML profiles file"), std::string::npos) << bad.out;
}

TEST(Cli, BadCommandLineIsAUsageError) {
  for (const char* args : {"frobnicate", "", "sim", "robots -d 999", "sim --no-such-flag x.json", "query"}) {
    CliRun r = run_cli(args);
    EXPECT_EQ(r.code, 2) << "comutar " << args << "\n" << r.out;
  }
  EXPECT_EQ(run_cli("--help").code, 0);
}

// The options of issue #16 refuse what cannot work, with a reason and before anything runs.
TEST(Cli, RestartAndExpectOptionsRefuseWhatCannotWork) {
  const std::string scenario = comutar::test::source_path("scenarios/transport_survey/fleet3.json");
  CliRun embedded = run_cli("sim " + scenario + " --restart-after 4 --no-images");
  EXPECT_EQ(embedded.code, 2) << embedded.out;
  EXPECT_NE(embedded.out.find("--restart-after restarts robot processes: it needs --processes"), std::string::npos)
      << embedded.out;
  EXPECT_EQ(embedded.out.find("simulated in"), std::string::npos) << "it ran anyway:\n" << embedded.out;
  for (const char* args : {"sim x.json --processes --restart-after -1", "dispatcher --store x.db --expect-wait -2",
                           "dispatcher --store x.db --holder-lease -1", "dispatcher --store x.db --holder-lease 100",
                           "sim x.json --holder-lease 2"}) {
    CliRun r = run_cli(args);
    EXPECT_EQ(r.code, 2) << "comutar " << args << "\n" << r.out;
  }
}

// Input that cannot be read is a failed command (1), not a usage error (2).
TEST(Cli, AManifestThatCannotBeReadIsAnInputError) {
  CliRun r = run_cli("validate /nonexistent/robot.json");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;
}

// A run whose auctioned task never completes is a failed run: exit 1, and it says which.
TEST(Cli, SimFailsWhenATaskDoesNotComplete) {
  CliRun r = run_cli("sim " + source_path("test/data/valid/unfinished_task.json") + " --no-images");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("task haul: not completed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unfinished_task.json: not every task completed"), std::string::npos) << r.out;
}

}  // namespace
