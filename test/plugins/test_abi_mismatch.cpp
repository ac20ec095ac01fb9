// Test plugin: built with COMUTAR_PLUGIN_ABI_VERSION=999 (see CMakeLists.txt), as if from another SDK.
#include <comutar/comutar.hpp>

namespace {
struct Old final : comutar::Action {
  static comutar::ActionManifest manifest() { return {.name = "from_another_abi"}; }
  comutar::Status step(comutar::ActionContext&) override { return {}; }
  std::vector<comutar::ConstraintFunction> constraints(const comutar::ActionContext&) const override { return {}; }
};
}  // namespace

COMUTAR_PLUGIN("test_abi_mismatch", r) { r.add_action<Old>(); }
