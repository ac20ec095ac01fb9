// What a runtime knows: action types (from plugins), resource kinds and information types.
// Plugins add to it through the loader; built-in kinds and types are always there.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "comutar/plugin.hpp"

namespace comutar {

struct ActionFactory {
  std::shared_ptr<void> library;  // keeps the plugin loaded; declared first so it is released last
  ActionManifest manifest;
  std::string plugin;        // the plugin's name
  std::string library_path;  // where it was loaded from
  ActionFactoryFn create;
};

class Catalog {
 public:
  Catalog();

  InformationTypeRegistry& types() { return types_; }
  const InformationTypeRegistry& types() const { return types_; }
  ResourceKindRegistry& kinds() { return kinds_; }
  const ResourceKindRegistry& kinds() const { return kinds_; }

  Status add_action(ActionFactory factory);
  const ActionFactory* find_action(std::string_view name) const;
  std::vector<const ActionFactory*> actions() const;

  // A new instance; the plugin stays loaded while the instance lives. A constructor that
  // throws, or a factory that returns null, is a kPluginError.
  Result<std::shared_ptr<Action>> create(std::string_view action_name) const;

 private:
  InformationTypeRegistry types_;
  ResourceKindRegistry kinds_;
  std::map<std::string, ActionFactory, std::less<>> actions_;
};

}  // namespace comutar
