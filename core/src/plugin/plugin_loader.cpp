#include "plugin/plugin_loader.hpp"

#include <dlfcn.h>

#include <array>
#include <cstdlib>
#include <set>
#include <sstream>

namespace comutar {
namespace {

struct Library {
  void* handle = nullptr;
  ~Library() {
    if (handle != nullptr) dlclose(handle);
  }
};

// Collects a plugin's registrations so that they can be checked and committed all at once.
class StagingRegistrar final : public PluginRegistrar {
 public:
  void add_action(ActionManifest manifest, ActionFactoryFn factory) override {
    actions.push_back({std::move(manifest), std::move(factory)});
  }
  void add_resource_kind(std::shared_ptr<const ResourceKind> kind) override { kinds.push_back(std::move(kind)); }
  void add_information_type(InformationType type) override { types.push_back(std::move(type)); }

  std::vector<std::pair<ActionManifest, ActionFactoryFn>> actions;
  std::vector<std::shared_ptr<const ResourceKind>> kinds;
  std::vector<InformationType> types;
};

std::string dl_error() {
  const char* e = dlerror();
  return e == nullptr ? std::string("unknown dlopen error") : std::string(e);
}

}  // namespace

void PluginLoader::add_search_path(std::filesystem::path dir) { paths_.push_back(std::move(dir)); }

std::vector<std::filesystem::path> PluginLoader::search_paths() const {
  std::vector<std::filesystem::path> out = paths_;
  if (const char* env = std::getenv(kPluginPathVariable)) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':')) {
      if (!item.empty()) out.emplace_back(item);
    }
  }
  return out;
}

Result<std::filesystem::path> PluginLoader::resolve(std::string_view name_or_path) const {
  namespace fs = std::filesystem;
  const std::string spec(name_or_path);
  if (spec.empty()) return Error(ErrorCode::kInvalidArgument, "empty plugin name");
  const bool is_path = spec.find('/') != std::string::npos || fs::path(spec).extension() == ".so";
  std::error_code ec;
  if (is_path) {
    if (!fs::is_regular_file(spec, ec)) return Error(ErrorCode::kNotFound, "plugin file " + spec + " does not exist");
    return fs::absolute(spec);
  }
  const auto dirs = search_paths();
  for (const auto& dir : dirs) {
    for (const auto& file : {"lib" + spec + ".so", spec + ".so"}) {
      fs::path candidate = dir / file;
      if (fs::is_regular_file(candidate, ec)) return fs::absolute(candidate);
    }
  }
  std::string searched;
  for (const auto& dir : dirs) searched += (searched.empty() ? "" : ", ") + dir.string();
  return Error(ErrorCode::kNotFound, "plugin '" + spec + "' not found (looked for lib" + spec + ".so in: " +
                                         (searched.empty() ? std::string("no search path; set ") + kPluginPathVariable
                                                           : searched) +
                                         ")");
}

namespace {

// The library opened and its entry point checked (ABI number, entry size, name).
struct OpenedPlugin {
  std::shared_ptr<Library> library;
  const ComutarPluginEntry* entry = nullptr;
  std::string name;
};

Result<OpenedPlugin> open_plugin(const std::string& path) {
  OpenedPlugin out;
  out.library = std::make_shared<Library>();
  dlerror();
  out.library->handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (out.library->handle == nullptr) {
    return Error(ErrorCode::kPluginError, "cannot load plugin " + path + ": " + dl_error());
  }
  dlerror();
  void* symbol = dlsym(out.library->handle, kPluginEntrySymbol);
  if (symbol == nullptr) {
    return Error(ErrorCode::kPluginError, "plugin " + path + " has no entry point '" + kPluginEntrySymbol +
                                              "' (was it built with COMUTAR_PLUGIN?)");
  }
  using EntryFn = const ComutarPluginEntry* (*)() noexcept;
  const ComutarPluginEntry* entry = reinterpret_cast<EntryFn>(symbol)();
  if (entry == nullptr) return Error(ErrorCode::kPluginError, "plugin " + path + " returned a null entry");
  if (entry->abi_version != kCorePluginAbiVersion) {
    return Error(ErrorCode::kAbiMismatch, "plugin " + path + " was built for plugin ABI " +
                                              std::to_string(entry->abi_version) + ", this comutar provides ABI " +
                                              std::to_string(kCorePluginAbiVersion) + "; rebuild the plugin");
  }
  if (entry->entry_size != sizeof(ComutarPluginEntry) || entry->register_plugin == nullptr) {
    return Error(ErrorCode::kAbiMismatch, "plugin " + path + " has an entry of " +
                                              std::to_string(entry->entry_size) + " bytes, expected " +
                                              std::to_string(sizeof(ComutarPluginEntry)));
  }
  out.entry = entry;
  out.name = entry->plugin_name != nullptr ? entry->plugin_name : "";
  if (out.name.empty()) return Error(ErrorCode::kPluginError, "plugin " + path + " has no name");
  return out;
}

// Checks everything a plugin staged before anything is committed: a failing plugin leaves the
// catalog untouched.
Status check_staged(const StagingRegistrar& staged, const Catalog& catalog, const std::string& plugin_name,
                    const std::string& path) {
  std::set<std::string> names;
  for (const auto& [manifest, factory] : staged.actions) {
    COMUTAR_RETURN_IF_ERROR(manifest.check());
    if (!factory) return Error(ErrorCode::kPluginError, "plugin '" + plugin_name + "': action '" + manifest.name + "' has no factory");
    if (!names.insert(manifest.name).second) {
      return Error(ErrorCode::kAlreadyExists,
                   "plugin '" + plugin_name + "' (" + path + ") registers action '" + manifest.name + "' twice");
    }
    if (const ActionFactory* existing = catalog.find_action(manifest.name)) {
      return Error(ErrorCode::kAlreadyExists, "action '" + manifest.name + "' of plugin '" + plugin_name + "' (" +
                                                  path + ") is already provided by plugin '" + existing->plugin +
                                                  "' (" + existing->library_path + ")");
    }
  }
  for (const auto& kind : staged.kinds) {
    if (!kind || catalog.kinds().find(kind->name()) != nullptr) {
      return Error(ErrorCode::kAlreadyExists, "plugin '" + plugin_name + "' registers resource kind '" +
                                                  std::string(kind ? kind->name() : "<null>") + "' which exists");
    }
  }
  for (const auto& type : staged.types) {
    if (catalog.types().contains(type.name)) {
      return Error(ErrorCode::kAlreadyExists,
                   "plugin '" + plugin_name + "' registers information type '" + type.name + "' which exists");
    }
  }
  return {};
}

// Moves what was staged into the catalog; everything from the plugin holds its library.
Result<PluginInfo> commit_staged(StagingRegistrar& staged, Catalog& catalog, const OpenedPlugin& plugin,
                                 const std::string& path) {
  PluginInfo info{plugin.name, path, {}, {}, {}};
  for (auto& type : staged.types) {
    info.information_types.push_back(type.name);
    COMUTAR_RETURN_IF_ERROR(catalog.types().add(std::move(type)));
  }
  for (auto& kind : staged.kinds) {
    info.resource_kinds.emplace_back(kind->name());
    // Alias the kind onto a holder that also owns the library, so the library outlives it.
    struct Holder {
      std::shared_ptr<void> library;
      std::shared_ptr<const ResourceKind> kind;
    };
    auto holder = std::make_shared<Holder>(Holder{plugin.library, kind});
    COMUTAR_RETURN_IF_ERROR(catalog.kinds().add(std::shared_ptr<const ResourceKind>(holder, holder->kind.get())));
  }
  for (auto& [manifest, factory] : staged.actions) {
    info.actions.push_back(manifest.name);
    COMUTAR_RETURN_IF_ERROR(
        catalog.add_action(ActionFactory{plugin.library, std::move(manifest), plugin.name, path, std::move(factory)}));
  }
  return info;
}

}  // namespace

Result<PluginInfo> PluginLoader::load(std::string_view name_or_path) {
  COMUTAR_ASSIGN_OR_RETURN(auto resolved, resolve(name_or_path));
  std::error_code ec;
  const std::string path = std::filesystem::weakly_canonical(resolved, ec).string();
  for (const auto& info : loaded_) {
    if (info.path == path) return info;
  }
  COMUTAR_ASSIGN_OR_RETURN(const OpenedPlugin plugin, open_plugin(path));
  StagingRegistrar staged;
  std::array<char, 1024> reason{};
  if (plugin.entry->register_plugin(&staged, reason.data(), reason.size()) != 0) {
    return Error(ErrorCode::kPluginError,
                 "plugin '" + plugin.name + "' (" + path + ") failed during registration: " + reason.data());
  }
  COMUTAR_RETURN_IF_ERROR(check_staged(staged, catalog_, plugin.name, path));
  auto info = commit_staged(staged, catalog_, plugin, path);
  // The staged copies hold plugin code (std::function managers); drop them while the library is held.
  staged.actions.clear();
  staged.kinds.clear();
  if (!info) return info.error();
  loaded_.push_back(*info);
  return info;
}

}  // namespace comutar
