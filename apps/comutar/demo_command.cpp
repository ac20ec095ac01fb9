// `comutar demo`: a scenario's robots composed, and its scripted admissions run.
#include "commands.hpp"

#include <iostream>

#include "embedded/embedded_runtime.hpp"
#include "manifest/manifest.hpp"
#include "plugin/plugin_loader.hpp"
#include "robot/plugin_watch.hpp"

namespace comutar::cli {

int demo(const CommonOptions& common, const DemoOptions& options) {
  auto scenario = load_scenario_manifest(options.scenario);
  if (!scenario.ok()) {
    print_issues(scenario.errors);
    return 1;
  }
  PluginWatch::watchdog(common.step_timeout);
  Catalog catalog;
  PluginLoader loader(catalog);
  loader.trust_manifest_paths(common.trust_plugin_paths);
  add_search_paths(loader, common);
  add_shipped_plugin_path(loader, common);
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
    const char* verb = to_string(ev.step.op);
    std::cout << "\n[t=" << ev.step.at << " s] " << verb << " " << ev.step.robot << "/" << ev.step.action << ": ";
    if (ev.step.op == ScriptOp::kRelease) {
      std::cout << (ev.ok ? "released" : "FAILED: " + ev.error) << "\n";
      return;
    }
    std::cout << (ev.ok ? (ev.step.op == ScriptOp::kActivate ? "ACTIVATED" : "ADMITTED") : "REFUSED") << "\n";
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
