// Test plugin: registers the same action name twice.
#include <comutar/comutar.hpp>

namespace {
struct Twice final : comutar::Action {
  static comutar::ActionManifest manifest() { return {.name = "twice"}; }
  comutar::Status step(comutar::ActionContext&) override { return {}; }
  std::vector<comutar::ConstraintFunction> constraints(const comutar::ActionContext&) const override { return {}; }
};
}  // namespace

COMUTAR_PLUGIN("test_duplicate_within", r) {
  r.add_action<Twice>();
  r.add_action<Twice>();
}
