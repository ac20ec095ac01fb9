// The comutar command line: each command fills a plain struct and calls the core.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace comutar::cli {

struct CommonOptions {
  std::vector<std::string> plugin_paths;  // --plugin-path, tried before $COMUTAR_PLUGIN_PATH
  std::filesystem::path executable;       // argv[0], to find the plugins installed beside it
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

int validate(const CommonOptions& common, const ValidateOptions& options);
int plugin_info(const CommonOptions& common, const PluginInfoOptions& options);
int demo(const CommonOptions& common, const DemoOptions& options);

}  // namespace comutar::cli
