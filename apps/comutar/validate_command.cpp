// `comutar validate`: a robot or scenario manifest checked against the plugins it names, and a
// world file (a scenario's own included) as the simulator would check it.
#include "commands.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "comutar/sim/world.hpp"
#include "embedded/embedded_runtime.hpp"
#include "manifest/manifest.hpp"
#include "model/input_file.hpp"
#include "plugin/plugin_loader.hpp"

namespace comutar::cli {

namespace {

namespace fs = std::filesystem;

// A world file: every issue with its path, as sim and sim-server would refuse it.
std::size_t check_world(const fs::path& file) {
  std::vector<sim::WorldIssue> issues;
  auto text = read_input_file(file);
  if (!text) {
    std::cerr << "error: " << text.error().message() << "\n";
    return 1;
  }
  if (auto j = parse_json_input(*text); !j) {  // with the path of a number that does not fit
    std::cerr << "error: " << file.string() << ": " << j.error().message() << "\n";
    return 1;
  }
  (void)sim::parse_world(*text, &issues);
  for (const auto& i : issues) std::cerr << "error: " << file.string() << ": " << i.path << ": " << i.message << "\n";
  return issues.size();
}

bool looks_like_world(const std::string& text) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  return j.is_object() && !j.contains("id") && !j.contains("robots") &&
         (j.contains("bounds") || j.contains("obstacles") || j.contains("boxes"));
}

std::size_t check_robot(const RobotManifest& robot, PluginLoader& loader, Catalog& catalog) {
  std::size_t problems = 0;
  if (const auto untrusted = untrusted_plugin_paths(robot, loader); !untrusted.empty()) {
    print_issues(untrusted);  // and nothing of it loaded
    return untrusted.size();
  }
  for (const auto& dir : plugin_search_paths(robot)) loader.add_search_path(dir);
  for (const auto& plugin : robot.plugins) {
    auto info = loader.load(plugin);
    if (!info) {
      std::cerr << "error: " << robot.source.string() << ": robot " << robot.id << ": " << info.error().message() << "\n";
      ++problems;
    }
  }
  auto issues = check_against_catalog(robot, catalog);
  print_issues(issues);
  return problems + issues.size();
}

// A robot on its own: no teammate's ledger, no environment's.
struct NoTeammates final : ResourceDirectory {
  DemandTarget* ledger_of_robot(std::string_view) override { return nullptr; }
  DemandTarget* environment_ledger() override { return nullptr; }
};

// What `sim` would refuse at start once the manifests are sound: every action's configure with
// its parameters, and (a scenario) every task against the actions that would bid for it.
std::size_t check_runnable(const std::string& file, const Result<std::unique_ptr<EmbeddedRuntime>>& rt) {
  if (rt) return 0;
  std::istringstream lines(rt.error().message());
  std::string line;
  std::getline(lines, line);  // "scenario 'x' cannot start:"
  std::size_t problems = 0;
  while (std::getline(lines, line)) {
    std::cerr << "error: " << file << ": " << line.substr(line.find_first_not_of(' ')) << "\n";
    ++problems;
  }
  if (problems == 0) std::cerr << "error: " << file << ": " << rt.error().message() << "\n";
  return std::max<std::size_t>(problems, 1);
}

}  // namespace

int validate(const CommonOptions& common, const ValidateOptions& options) {
  const auto read = read_input_file(options.manifest);
  if (!read) {
    std::cerr << "error: " << read.error().message() << "\n";
    return 1;
  }
  const std::string& text = *read;
  if (looks_like_world(text)) {
    const std::size_t problems = check_world(options.manifest);
    if (problems == 0) std::cout << "ok: world " << options.manifest.string() << "\n";
    return problems == 0 ? 0 : 1;
  }
  Catalog catalog;
  PluginLoader loader(catalog);
  loader.trust_manifest_paths(common.trust_plugin_paths);
  add_search_paths(loader, common);
  const std::string kind = detect_manifest_kind(text);
  std::size_t problems = 0;
  if (kind == "scenario") {
    auto scenario = parse_scenario_manifest(text, options.manifest);
    if (!scenario.ok()) {
      print_issues(scenario.errors);
      return 1;
    }
    add_shipped_plugin_path(loader, common);
    if (!scenario.value->world.empty()) problems += check_world(options.manifest.parent_path() / scenario.value->world);
    for (const auto& place : scenario.value->robots) problems += check_robot(place.robot, loader, catalog);
    if (problems == 0) {
      problems = check_runnable(options.manifest.string(), EmbeddedRuntime::create(*scenario.value, loader, catalog));
    }
    if (problems == 0) {
      std::cout << "ok: scenario " << scenario.value->name << " (" << scenario.value->robots.size() << " robots, "
                << scenario.value->tasks.size() << " tasks, " << scenario.value->script.size() << " script steps)\n";
    }
  } else {
    auto robot = parse_robot_manifest(text, options.manifest);
    if (!robot.ok()) {
      print_issues(robot.errors);
      return 1;
    }
    add_shipped_plugin_path(loader, common);
    problems = check_robot(*robot.value, loader, catalog);
    NoTeammates alone;
    if (problems == 0) {
      if (auto composed = Robot::compose(*robot.value, catalog, alone); !composed) {
        std::cerr << "error: " << options.manifest.string() << ": " << composed.error().message() << "\n";
        problems = 1;
      }
    }
    if (problems == 0) {
      std::cout << "ok: robot " << robot.value->id << " (" << robot.value->actions.size() << " actions, "
                << robot.value->resources.size() << " resources)\n";
    }
  }
  return problems == 0 ? 0 : 1;
}

}  // namespace comutar::cli
