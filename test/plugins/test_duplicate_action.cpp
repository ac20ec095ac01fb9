// Test plugin: provides an action whose name test_demands already uses.
#include <comutar/comutar.hpp>

namespace {
struct Clash final : comutar::Action {
  static comutar::ActionManifest manifest() { return {.name = "bandwidth_demand", .description = "a clash"}; }
  comutar::Status step(comutar::ActionContext&) override { return {}; }
  std::vector<comutar::ConstraintFunction> constraints(const comutar::ActionContext&) const override { return {}; }
};
}  // namespace

COMUTAR_PLUGIN("test_duplicate_action", r) { r.add_action<Clash>(); }
