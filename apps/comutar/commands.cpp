// Helpers every command shares: the plugin search order, manifest issues, the data plane.
#include "commands.hpp"

#include <chrono>
#include <filesystem>
#include <future>
#include <memory>
#include <thread>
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

Result<RobotManifest> load_robot_with_plugins(const fs::path& file, const CommonOptions& common, PluginLoader& loader) {
  auto manifest = load_robot_manifest(file);
  if (!manifest.ok()) {
    std::string text;
    for (const auto& e : manifest.errors) text += (text.empty() ? "" : "\nerror: ") + e.to_string();
    return Error(ErrorCode::kInvalidArgument, text);
  }
  loader.trust_manifest_paths(common.trust_plugin_paths);
  if (const auto untrusted = untrusted_plugin_paths(*manifest.value, loader); !untrusted.empty()) {
    return Error(ErrorCode::kInvalidArgument, issues_on_one_line(untrusted));
  }
  for (const auto& p : common.plugin_paths) loader.add_search_path(p);
  for (const auto& dir : plugin_search_paths(*manifest.value)) loader.add_search_path(dir);
  add_shipped_plugin_path(loader, common);
  for (const auto& plugin : manifest.value->plugins) COMUTAR_RETURN_IF_ERROR(loader.load(plugin).status());
  return *manifest.value;
}

// Leaves the domain from the watchdog's thread, waiting at most `seconds`: a DDS callback waiting
// for the stuck control thread would hold it forever, and then peers wait out the lease.
void leave_within(DataPlane& plane, double seconds, const std::string& who) {
  std::cerr << "leaving the DDS domain, so that " << who << " tasks move" << std::endl;
  auto left = std::make_shared<std::promise<void>>();
  std::future<void> done = left->get_future();
  std::thread([&plane, left] {
    plane.leave_now();
    left->set_value();
  }).detach();
  if (done.wait_for(std::chrono::duration<double>(seconds)) != std::future_status::ready) {
    std::cerr << "could not leave within " << seconds << " s: peers will see it go when its lease lapses" << std::endl;
  }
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
