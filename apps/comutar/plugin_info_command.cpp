// `comutar plugin-info`: what a plugin declares, printed from its code.
#include "commands.hpp"

#include <iostream>

#include "plugin/describe.hpp"
#include "plugin/plugin_loader.hpp"

namespace comutar::cli {

int plugin_info(const CommonOptions& common, const PluginInfoOptions& options) {
  Catalog catalog;
  PluginLoader loader(catalog);
  add_search_paths(loader, common);
  add_shipped_plugin_path(loader, common);
  auto info = loader.load(options.plugin);
  if (!info) {
    std::cerr << "error: " << info.error().to_string() << "\n";
    return 1;
  }
  std::cout << describe_plugin(*info, catalog) << "\n";
  return 0;
}

}  // namespace comutar::cli
