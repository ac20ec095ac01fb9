#include "plugin/describe.hpp"

#include <nlohmann/json.hpp>

#include "comutar/plugin.hpp"
#include "model/version.hpp"

namespace comutar {
namespace {

using nlohmann::ordered_json;

ordered_json value_json(const ParamValue& v) {
  return std::visit([](const auto& x) { return ordered_json(x); }, v);
}

const char* owner_name(ResourceOwner o) {
  switch (o) {
    case ResourceOwner::kSelf: return "self";
    case ResourceOwner::kRobot: return "robot";
    case ResourceOwner::kEnvironment: return "environment";
  }
  return "?";
}

ordered_json manifest_json(const ActionManifest& m) {
  ordered_json j;
  j["name"] = m.name;
  j["description"] = m.description;
  auto ports = [](const std::vector<Port>& ps) {
    ordered_json a = ordered_json::array();
    for (const Port& p : ps) a.push_back({{"name", p.name}, {"type", p.type}, {"description", p.description}});
    return a;
  };
  j["inputs"] = ports(m.inputs);
  j["outputs"] = ports(m.outputs);
  j["tasks"] = m.tasks;
  ordered_json params = ordered_json::array();
  for (const ParamSpec& p : m.params) {
    ordered_json pj{{"name", p.name}, {"type", to_string(p.type)}, {"default", value_json(p.default_value)}};
    if (p.min) pj["min"] = *p.min;
    if (p.max) pj["max"] = *p.max;
    if (!p.unit.empty()) pj["unit"] = p.unit;
    pj["description"] = p.description;
    params.push_back(std::move(pj));
  }
  j["params"] = params;
  ordered_json cs = ordered_json::array();
  for (const ConstraintDecl& c : m.constraints) {
    cs.push_back({{"owner", owner_name(c.owner)}, {"resource", c.resource}, {"kind", c.kind}, {"description", c.description}});
  }
  j["constraints"] = cs;
  return j;
}

}  // namespace

std::string to_json(const ActionManifest& manifest, int indent) { return manifest_json(manifest).dump(indent); }

std::string describe_plugin(const PluginInfo& info, const Catalog& catalog, int indent) {
  ordered_json j;
  j["plugin"] = info.name;
  j["path"] = info.path;
  j["abi_version"] = COMUTAR_PLUGIN_ABI_VERSION;  // a plugin loads only when built for this one
  j["comutar_version"] = version();                // the framework that read it
  ordered_json actions = ordered_json::array();
  for (const auto& name : info.actions) {
    if (const ActionFactory* f = catalog.find_action(name)) actions.push_back(manifest_json(f->manifest));
  }
  j["actions"] = actions;
  ordered_json kinds = ordered_json::array();
  for (const auto& name : info.resource_kinds) {
    if (auto k = catalog.kinds().find(name)) {
      kinds.push_back({{"name", name}, {"codomain", std::string(k->codomain())}, {"unit", std::string(k->unit())}});
    }
  }
  j["resource_kinds"] = kinds;
  ordered_json types = ordered_json::array();
  for (const auto& name : info.information_types) {
    if (const InformationType* t = catalog.types().find(name)) {
      types.push_back({{"name", t->name}, {"idl_type", t->idl_type}, {"description", t->description}});
    }
  }
  j["information_types"] = types;
  return j.dump(indent);
}

}  // namespace comutar
