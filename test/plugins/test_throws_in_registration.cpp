// Test plugin: throws while registering; the loader must report it and register nothing.
#include <stdexcept>

#include <comutar/comutar.hpp>

namespace {
struct Fine final : comutar::Action {
  static comutar::ActionManifest manifest() { return {.name = "registered_before_throw"}; }
  comutar::Status step(comutar::ActionContext&) override { return {}; }
  std::vector<comutar::ConstraintFunction> constraints(const comutar::ActionContext&) const override { return {}; }
};
}  // namespace

COMUTAR_PLUGIN("test_throws_in_registration", r) {
  r.add_action<Fine>();
  throw std::runtime_error("registration exploded");
}
