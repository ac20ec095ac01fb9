// comutar: validate manifests, show what a plugin provides, run the demo scenario.
#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"comutar: multi-robot task allocation and coordination"};
  app.require_subcommand(1);
  comutar::cli::CommonOptions common;
  common.executable = argv[0];
  app.add_option("-P,--plugin-path", common.plugin_paths, "folder to search for plugins (repeatable)");

  comutar::cli::ValidateOptions validate;
  auto* v = app.add_subcommand("validate", "check a robot or scenario manifest against the plugins it names");
  v->add_option("manifest", validate.manifest, "robot or scenario JSON file")->required();

  comutar::cli::PluginInfoOptions info;
  auto* p = app.add_subcommand("plugin-info", "print the actions, resource kinds and types a plugin provides");
  p->add_option("plugin", info.plugin, "plugin file, or a name searched for as lib<name>.so")->required();

  comutar::cli::DemoOptions demo;
  auto* d = app.add_subcommand("demo", "compose a scenario's robots and run its scripted admissions");
  d->add_option("scenario", demo.scenario, "scenario JSON file")->required();

  CLI11_PARSE(app, argc, argv);
  if (v->parsed()) return comutar::cli::validate(common, validate);
  if (p->parsed()) return comutar::cli::plugin_info(common, info);
  return comutar::cli::demo(common, demo);
}
