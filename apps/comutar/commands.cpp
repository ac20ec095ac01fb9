// Helpers every command shares: the plugin search order, manifest issues, the data plane.
#include "commands.hpp"

#include <filesystem>
#include <iostream>

#include "manifest/manifest.hpp"
#include "plugin/plugin_loader.hpp"
#include "security/identity.hpp"

namespace comutar::cli {
namespace fs = std::filesystem;

void add_search_paths(PluginLoader& loader, const CommonOptions& common) {
  for (const auto& p : common.plugin_paths) loader.add_search_path(p);
}

fs::path shipped_plugin_dir(const CommonOptions& common) {
  std::error_code ec;
  fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (ec) exe = fs::absolute(common.executable);
  // The build tree mirrors the install tree: bin/comutar and <libdir>/comutar/plugins/.
  const fs::path dir = (exe.parent_path() / COMUTAR_PLUGIN_DIR_FROM_BIN).lexically_normal();
  return fs::is_directory(dir, ec) ? dir : fs::path();
}

void add_shipped_plugin_path(PluginLoader& loader, const CommonOptions& common) {
  const fs::path dir = shipped_plugin_dir(common);
  if (!dir.empty()) loader.add_search_path(dir);
}

void print_issues(const std::vector<ManifestIssue>& issues) {
  for (const auto& i : issues) std::cerr << "error: " << i.to_string() << "\n";
}

Result<std::string> name_on_market(const DomainOptions& d, const std::string& otherwise) {
  if (d.security.empty()) return otherwise;
  COMUTAR_ASSIGN_OR_RETURN(const security::Identity id, security::load_identity(d.security));
  return id.name;
}

Result<std::unique_ptr<DataPlane>> open_plane(const DomainOptions& d, const InformationTypeRegistry& types,
                                              const std::string& name) {
  DataPlaneOptions o;
  o.domain_id = d.domain;
  o.participant_name = name;
  o.transport = d.transport;
  o.security = d.security;
  return DataPlane::create(o, types);
}

}  // namespace comutar::cli
