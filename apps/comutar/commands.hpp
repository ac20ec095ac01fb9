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

struct ExplainOptions {
  std::string query;
  double producer_rate_hz = 0.0;  // to show downsampling; 0 = unknown
  double sensor_range = 8.0;      // for the position demand
};

struct DomainOptions {
  int domain = 0;
  double wait = 2.0;  // seconds to listen for robots or answers
};

struct EchoOptions {
  std::string query;
  std::size_t count = 0;  // stop after this many samples; 0 = until the query's duration ends
};

int validate(const CommonOptions& common, const ValidateOptions& options);
int explain(const ExplainOptions& options);
int robots(const DomainOptions& domain);
int echo(const DomainOptions& domain, const EchoOptions& options);
int plugin_info(const CommonOptions& common, const PluginInfoOptions& options);
int demo(const CommonOptions& common, const DemoOptions& options);

}  // namespace comutar::cli
