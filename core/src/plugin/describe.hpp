// Prints what plugins declare, from their code: an action manifest as JSON (the format the
// `comutar plugin-info` command shows and docs/ quote).
#pragma once

#include <string>

#include "comutar/action.hpp"
#include "plugin/plugin_loader.hpp"

namespace comutar {

std::string to_json(const ActionManifest& manifest, int indent = 2);
// Every action, resource kind and information type a loaded plugin registered.
std::string describe_plugin(const PluginInfo& info, const Catalog& catalog, int indent = 2);

}  // namespace comutar
