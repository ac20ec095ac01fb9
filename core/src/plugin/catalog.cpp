#include "plugin/catalog.hpp"

namespace comutar {

Catalog::Catalog()
    : types_(InformationTypeRegistry::with_builtins()), kinds_(ResourceKindRegistry::with_builtins()) {}

Status Catalog::add_action(ActionFactory factory) {
  COMUTAR_RETURN_IF_ERROR(factory.manifest.check());
  auto it = actions_.find(factory.manifest.name);
  if (it != actions_.end()) {
    return Error(ErrorCode::kAlreadyExists, "action '" + factory.manifest.name + "' from " +
                                                factory.library_path + " is already provided by " +
                                                it->second.library_path);
  }
  std::string key = factory.manifest.name;
  actions_.emplace(std::move(key), std::move(factory));
  return {};
}

const ActionFactory* Catalog::find_action(std::string_view name) const {
  auto it = actions_.find(name);
  return it == actions_.end() ? nullptr : &it->second;
}

std::vector<const ActionFactory*> Catalog::actions() const {
  std::vector<const ActionFactory*> out;
  for (const auto& [name, f] : actions_) out.push_back(&f);
  return out;
}

Result<std::shared_ptr<Action>> Catalog::create(std::string_view action_name) const {
  const ActionFactory* f = find_action(action_name);
  if (f == nullptr) return Error(ErrorCode::kNotFound, "no action named '" + std::string(action_name) + "'");
  std::unique_ptr<Action> raw;
  try {
    raw = f->create();
  } catch (const std::exception& e) {
    return Error(ErrorCode::kPluginError,
                 "constructor of action '" + std::string(action_name) + "' threw: " + e.what());
  } catch (...) {
    return Error(ErrorCode::kPluginError,
                 "constructor of action '" + std::string(action_name) + "' threw a non-standard exception");
  }
  if (!raw) return Error(ErrorCode::kPluginError, "factory of action '" + std::string(action_name) + "' returned null");
  std::shared_ptr<void> library = f->library;
  // The deleter runs the plugin's destructor, then lets go of the library.
  return std::shared_ptr<Action>(raw.release(), [library](Action* a) { delete a; });
}

}  // namespace comutar
