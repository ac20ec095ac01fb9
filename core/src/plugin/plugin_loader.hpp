// Loads action plugins (.so) at run time into a Catalog: resolves names through search paths
// (the manifest's, then $COMUTAR_PLUGIN_PATH), checks the entry point's ABI, and registers
// everything a plugin offers or nothing at all. A library stays loaded while anything from it lives.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "plugin/catalog.hpp"

namespace comutar {

// What this core was built with (plugins that set the macro otherwise are refused).
inline constexpr std::uint32_t kCorePluginAbiVersion = COMUTAR_PLUGIN_ABI_VERSION;
inline constexpr const char* kPluginPathVariable = "COMUTAR_PLUGIN_PATH";

struct PluginInfo {
  std::string name;
  std::string path;
  std::vector<std::string> actions;
  std::vector<std::string> resource_kinds;
  std::vector<std::string> information_types;
};

class PluginLoader {
 public:
  explicit PluginLoader(Catalog& catalog) : catalog_(catalog) {}

  void add_search_path(std::filesystem::path dir);
  // The search paths in the order they are tried: those added, then $COMUTAR_PLUGIN_PATH.
  std::vector<std::filesystem::path> search_paths() const;

  // A path (contains '/' or ends in .so) is used as is; a bare name N is looked up as libN.so
  // and N.so in each search path.
  Result<std::filesystem::path> resolve(std::string_view name_or_path) const;

  // Loading the same file twice returns the first load's info and registers nothing new.
  Result<PluginInfo> load(std::string_view name_or_path);

  const std::vector<PluginInfo>& loaded() const { return loaded_; }

  // Whether a manifest may name its plugins by file path and search absolute folders
  // (`comutar --trust-plugin-paths`): code its author chose, from anywhere. Off: a manifest's
  // plugins are names found on the plugin path (manifest/manifest.hpp, untrusted_plugin_paths).
  void trust_manifest_paths(bool trust) { trust_manifest_paths_ = trust; }
  bool trusts_manifest_paths() const { return trust_manifest_paths_; }

 private:
  Catalog& catalog_;
  bool trust_manifest_paths_ = false;
  std::vector<std::filesystem::path> paths_;
  std::vector<PluginInfo> loaded_;
};

}  // namespace comutar
