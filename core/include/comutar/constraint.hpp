// Constraint functions φ(t) (paper §III-A): how much of a share-restricted resource an action
// needs at time t, on its own robot, on another robot (coordination, §III-D) or in the environment.
#pragma once

#include <functional>
#include <string>
#include <utility>

#include "comutar/resource.hpp"

namespace comutar {

using Time = double;  // seconds on the runtime's clock (simulated or wall)

enum class ResourceOwner { kSelf, kRobot, kEnvironment };

// Which resource a constraint lands on: l = self, another robot, or the environment (l = 0).
struct ResourceRef {
  ResourceOwner owner = ResourceOwner::kSelf;
  std::string robot;     // robot id when owner == kRobot
  std::string resource;  // resource name on that owner, e.g. "bandwidth"

  static ResourceRef self(std::string resource) { return {ResourceOwner::kSelf, {}, std::move(resource)}; }
  static ResourceRef on_robot(std::string robot, std::string resource) {
    return {ResourceOwner::kRobot, std::move(robot), std::move(resource)};
  }
  static ResourceRef environment(std::string resource) {
    return {ResourceOwner::kEnvironment, {}, std::move(resource)};
  }
  std::string describe() const;
  friend bool operator==(const ResourceRef&, const ResourceRef&) = default;
};

// φ: R -> C, evaluated when the runtime asks (every admission check and control tick).
class ConstraintFunction {
 public:
  using Fn = std::function<ResourceValue(Time)>;
  ConstraintFunction(ResourceRef target, std::string kind, Fn phi)
      : target_(std::move(target)), kind_(std::move(kind)), phi_(std::move(phi)) {}
  static ConstraintFunction constant(ResourceRef target, std::string kind, ResourceValue value) {
    return ConstraintFunction(std::move(target), std::move(kind), [v = std::move(value)](Time) { return v; });
  }
  const ResourceRef& target() const noexcept { return target_; }
  const std::string& kind() const noexcept { return kind_; }
  ResourceValue operator()(Time t) const { return phi_(t); }

 private:
  ResourceRef target_;
  std::string kind_;
  Fn phi_;
};

}  // namespace comutar
