#include "commands.hpp"

#include <fstream>
#include <iostream>
#include <sstream>

#include "describe.hpp"
#include "embedded_runtime.hpp"
#include "manifest.hpp"
#include "plugin_loader.hpp"

namespace comutar::cli {
namespace {

namespace fs = std::filesystem;

// Search order: --plugin-path, the manifest's plugin_paths (added later), $COMUTAR_PLUGIN_PATH,
// then the plugins shipped with this executable (build tree or install tree).
void add_search_paths(PluginLoader& loader, const CommonOptions& common) {
  for (const auto& p : common.plugin_paths) loader.add_search_path(p);
}

void add_shipped_paths(PluginLoader& loader, const CommonOptions& common) {
  std::error_code ec;
  fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (ec) exe = fs::absolute(common.executable);
  const fs::path bin = exe.parent_path();
  // The build tree mirrors the install tree: bin/comutar and <libdir>/comutar/plugins/.
  const fs::path dir = (bin / COMUTAR_PLUGIN_DIR_FROM_BIN).lexically_normal();
  if (fs::is_directory(dir, ec)) loader.add_search_path(dir);
}

std::string read_text(const fs::path& file, bool& ok) {
  std::ifstream in(file);
  ok = static_cast<bool>(in);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void print_issues(const std::vector<ManifestIssue>& issues) {
  for (const auto& i : issues) std::cerr << "error: " << i.to_string() << "\n";
}

// Loads a robot's plugins and checks it against them; returns the number of problems.
std::size_t check_robot(const RobotManifest& robot, PluginLoader& loader, Catalog& catalog) {
  std::size_t problems = 0;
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

}  // namespace

int validate(const CommonOptions& common, const ValidateOptions& options) {
  bool readable = false;
  const std::string text = read_text(options.manifest, readable);
  if (!readable) {
    std::cerr << "error: cannot open " << options.manifest << "\n";
    return 2;
  }
  Catalog catalog;
  PluginLoader loader(catalog);
  add_search_paths(loader, common);
  const std::string kind = detect_manifest_kind(text);
  std::size_t problems = 0;
  if (kind == "scenario") {
    auto scenario = parse_scenario_manifest(text, options.manifest);
    if (!scenario.ok()) {
      print_issues(scenario.errors);
      return 1;
    }
    add_shipped_paths(loader, common);
    for (const auto& place : scenario.value->robots) problems += check_robot(place.robot, loader, catalog);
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
    add_shipped_paths(loader, common);
    problems = check_robot(*robot.value, loader, catalog);
    if (problems == 0) {
      std::cout << "ok: robot " << robot.value->id << " (" << robot.value->actions.size() << " actions, "
                << robot.value->resources.size() << " resources)\n";
    }
  }
  return problems == 0 ? 0 : 1;
}

int plugin_info(const CommonOptions& common, const PluginInfoOptions& options) {
  Catalog catalog;
  PluginLoader loader(catalog);
  add_search_paths(loader, common);
  add_shipped_paths(loader, common);
  auto info = loader.load(options.plugin);
  if (!info) {
    std::cerr << "error: " << info.error().to_string() << "\n";
    return 1;
  }
  std::cout << describe_plugin(*info, catalog) << "\n";
  return 0;
}

int demo(const CommonOptions& common, const DemoOptions& options) {
  auto scenario = load_scenario_manifest(options.scenario);
  if (!scenario.ok()) {
    print_issues(scenario.errors);
    return 1;
  }
  Catalog catalog;
  PluginLoader loader(catalog);
  add_search_paths(loader, common);
  add_shipped_paths(loader, common);
  auto runtime = EmbeddedRuntime::create(*scenario.value, loader, catalog);
  if (!runtime) {
    std::cerr << "error: " << runtime.error().message() << "\n";
    return 1;
  }
  auto& rt = **runtime;
  std::cout << "scenario " << scenario.value->name << ": " << scenario.value->description << "\n\n";
  for (const auto& info : loader.loaded()) {
    std::cout << "loaded plugin " << info.name << " (" << info.path << "): ";
    for (std::size_t i = 0; i < info.actions.size(); ++i) std::cout << (i ? ", " : "") << info.actions[i];
    std::cout << "\n";
  }
  for (const auto& robot : rt.robots()) {
    std::cout << "robot " << robot->id() << ": resources";
    for (const auto& u : robot->ledger().usage(0.0)) {
      auto kind = catalog.kinds().find(u.kind);
      std::cout << " " << u.resource << "=" << (kind->needs_capacity() ? kind->describe(u.capacity) : "SE(2)");
    }
    std::cout << "; actions";
    for (const auto& inst : robot->instances()) std::cout << " " << inst << "(" << robot->manifest_of(inst)->name << ")";
    std::cout << "\n";
  }
  for (const auto& task : scenario.value->tasks) {
    std::cout << "task " << task.id << " (" << task.kind << ", at " << task.at << " s): capable actions:";
    auto capable = rt.capable_of(task.kind);
    if (capable.empty()) std::cout << " none";
    for (const auto& [robot, inst] : capable) std::cout << " " << robot << "/" << inst;
    std::cout << "\n";
  }
  std::cout << "\nscripted admissions (Eq. 5: ⊕ of every reserved φ(t) and the new ones ≺ φ_max):\n";
  int admitted = 0;
  int refused = 0;
  rt.run_script([&](const ScriptEvent& ev) {
    const char* verb = ev.step.op == ScriptOp::kAdmit ? "admit" : "release";
    std::cout << "\n[t=" << ev.step.at << " s] " << verb << " " << ev.step.robot << "/" << ev.step.action << ": ";
    if (ev.step.op == ScriptOp::kRelease) {
      std::cout << (ev.ok ? "released" : "FAILED: " + ev.error) << "\n";
      return;
    }
    std::cout << (ev.ok ? "ADMITTED" : "REFUSED") << "\n";
    (ev.ok ? admitted : refused)++;
    for (const auto& line : ev.admission.explanations) std::cout << "    " << line << "\n";
    for (const auto& line : ev.admission.refusals) {
      if (std::find(ev.admission.explanations.begin(), ev.admission.explanations.end(), line) ==
          ev.admission.explanations.end()) {
        std::cout << "    refused: " << line << "\n";
      }
    }
    if (!ev.error.empty()) std::cout << "    error: " << ev.error << "\n";
  });
  std::cout << "\n" << admitted << " admitted, " << refused << " refused\n";
  for (const auto& robot : rt.robots()) {
    std::cout << "final ledger of " << robot->id() << ":";
    for (const auto& holder : robot->ledger().holders()) std::cout << " " << holder;
    std::cout << "\n";
  }
  return 0;
}

}  // namespace comutar::cli
