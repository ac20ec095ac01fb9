// The resource ledger of one owner (a robot, or the environment): its share-restricted resources
// with their capacities, and every demand reserved on them by any action of any robot. Admission
// is Eq. 5 evaluated at time t: ⊕ of all reserved φ(t) and the new ones, ≺ φ_max, per resource.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "comutar/action.hpp"
#include "comutar/constraint.hpp"
#include "comutar/resource.hpp"

namespace comutar {

// One reserved (or proposed) constraint function on a resource of this ledger's owner.
struct Demand {
  std::string holder;    // who holds it: "<robot>/<action instance>"
  std::string resource;  // resource name on the owner
  ConstraintFunction phi;
  std::shared_ptr<const void> keepalive;  // the action (and so its plugin) that φ's code lives in
};

// The outcome of an admission test; refusals say which resource and why.
struct Admission {
  std::vector<std::string> refusals;
  std::vector<std::string> explanations;  // one line per resource touched, fitting or not
  bool admitted() const { return refusals.empty(); }
  void merge(Admission other);
};

// Where the demands on one owner's resources are checked, reserved and released: the owner's
// ledger in this process, or a proxy that carries them to the owner on another machine, which
// admits and enforces them there (RemoteLedger, the distributed mode).
class DemandTarget {
 public:
  virtual ~DemandTarget() = default;
  virtual const std::string& owner() const = 0;
  // The kind of one of the owner's resources; null when it has no such resource.
  virtual std::shared_ptr<const ResourceKind> kind_of(std::string_view name) const = 0;
  // Would `extra` fit together with everything reserved, at time t? Nothing changes.
  virtual Admission check(const std::vector<Demand>& extra, Time t) const = 0;
  // Checks, then records the demands; a refusal reserves nothing (kResourceExceeded).
  virtual Status reserve(std::vector<Demand> demands, Time t) = 0;
  // Drops every demand of `holder`; returns how many were dropped.
  virtual std::size_t release(std::string_view holder) = 0;
};

class ResourceLedger final : public DemandTarget {
 public:
  explicit ResourceLedger(std::string owner) : owner_(std::move(owner)) {}

  const std::string& owner() const override { return owner_; }
  Status add_resource(std::string name, std::shared_ptr<const ResourceKind> kind, ResourceValue capacity);
  bool has_resource(std::string_view name) const { return resources_.find(name) != resources_.end(); }
  std::shared_ptr<const ResourceKind> kind_of(std::string_view name) const override;

  Admission check(const std::vector<Demand>& extra, Time t) const override;
  Status reserve(std::vector<Demand> demands, Time t) override;
  std::size_t release(std::string_view holder) override;

  std::vector<ResourceUsage> usage(Time t) const;
  // ⊕ of the demands on one resource at t, leaving out some holders (actions being stalled);
  // nullopt when this owner has no such resource.
  std::optional<ResourceValue> load(std::string_view resource, Time t, const std::set<std::string>& excluding = {}) const;
  std::vector<std::string> holders() const;
  // Each demand reserved, with its value at t (one whose φ fails at t is left out).
  struct Hold {
    std::string holder, resource;
    ResourceValue value;
  };
  std::vector<Hold> holds(Time t) const;
  std::size_t demand_count() const { return demands_.size(); }

 private:
  struct Entry {
    std::shared_ptr<const ResourceKind> kind;
    ResourceValue capacity;
  };
  std::string owner_;
  std::map<std::string, Entry, std::less<>> resources_;
  std::vector<Demand> demands_;
};

}  // namespace comutar
