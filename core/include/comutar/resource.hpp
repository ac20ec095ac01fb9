// Share-restricted resources (paper §III-A, Def. 2, Eq. 1-5): a kind gives the codomain C,
// the compound operator ⊕, the comparison ≺ and the form of the capacity φ_max.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "comutar/result.hpp"

namespace comutar {

struct Aabb {
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;  // [x0, x1] x [y0, y1], metres
  friend bool operator==(const Aabb&, const Aabb&) = default;
};

struct Disc {
  double x = 0.0, y = 0.0, radius = 0.0;
};

// A planar region of admissible robot positions: a box to stay in (or the whole plane) minus
// discs to keep out of. Closed under intersection, which is all the position kind needs; the
// simulator replaces it with FCL-backed regions in configuration and velocity space.
class Region {
 public:
  static Region everywhere() { return Region(); }
  static Region nowhere();
  static Region box(double x0, double x1, double y0, double y1);
  static Region box(const Aabb& b) { return box(b.x0, b.x1, b.y0, b.y1); }

  Region& keep_out(Disc disc);
  Region intersect(const Region& other) const;
  bool contains(double x, double y) const;
  // How far (x, y) is from being inside: 0 inside, else the distance to the stay-in box or the
  // depth inside a keep-out disc, whichever is larger (infinity for nowhere).
  double outside_by(double x, double y) const;
  // How far (x, y) is from leaving: every point nearer than this is inside too (0 outside,
  // infinity for the whole plane).
  double clearance(double x, double y) const;
  // Empty when the stay-in box is degenerate or the keep-out discs cover all of it (tested on
  // a grid of 1/64 of the box per side, so slivers narrower than that count as empty).
  bool empty() const;
  std::string describe() const;

  const std::optional<Aabb>& bounds() const noexcept { return bounds_; }
  const std::vector<Disc>& keep_out_discs() const noexcept { return keep_out_; }
  bool is_nowhere() const noexcept { return nowhere_; }

 private:
  bool nowhere_ = false;
  std::optional<Aabb> bounds_;
  std::vector<Disc> keep_out_;
};

// Base for values of resource kinds that plugins define.
class CustomResourceValue {
 public:
  virtual ~CustomResourceValue() = default;
  virtual std::string describe() const = 0;
};

// An element of some codomain C: a scalar (bandwidth, CPU, energy), a region (position), or a
// plugin-defined value.
using ResourceValue = std::variant<double, Region, std::shared_ptr<const CustomResourceValue>>;

class ResourceKind {
 public:
  virtual ~ResourceKind() = default;
  virtual std::string_view name() const = 0;       // "bandwidth"
  virtual std::string_view codomain() const = 0;   // human-readable C, e.g. "R (Mb/s)"
  virtual std::string_view unit() const { return {}; }
  // Whether a manifest must give φ_max (the position kind's φ_max is always ∅).
  virtual bool needs_capacity() const { return true; }
  // The demand of an action that does not use the resource: neutral element of ⊕.
  virtual ResourceValue identity() const = 0;
  virtual ResourceValue compose(const ResourceValue& a, const ResourceValue& b) const = 0;  // ⊕
  virtual bool fits(const ResourceValue& total, const ResourceValue& capacity) const = 0;  // ≺
  // How ⊕ is printed in explanations ("+" for sums, "∩" for intersections).
  virtual std::string_view compose_symbol() const { return "⊕"; }
  // φ_max from the manifest's number (nullopt when the manifest gives none).
  virtual Result<ResourceValue> capacity_from(std::optional<double> number) const = 0;
  // Is this a well-formed demand φ(t) of this kind? (right codomain, finite, non-negative, ...)
  virtual Status check_value(const ResourceValue& value) const = 0;
  virtual std::string describe(const ResourceValue& value) const = 0;
};

// ⊕ = +, ≺ = ≤ over the non-negative reals: bandwidth, CPU, energy and the like.
class ScalarResourceKind final : public ResourceKind {
 public:
  ScalarResourceKind(std::string name, std::string unit, std::string codomain);
  std::string_view name() const override { return name_; }
  std::string_view codomain() const override { return codomain_; }
  std::string_view unit() const override { return unit_; }
  ResourceValue identity() const override { return 0.0; }
  std::string_view compose_symbol() const override { return "+"; }
  ResourceValue compose(const ResourceValue& a, const ResourceValue& b) const override;
  bool fits(const ResourceValue& total, const ResourceValue& capacity) const override;
  Result<ResourceValue> capacity_from(std::optional<double> number) const override;
  Status check_value(const ResourceValue& value) const override;
  std::string describe(const ResourceValue& value) const override;

 private:
  std::string name_, unit_, codomain_;
};

// ⊕ = ∩, ≺ = "is not empty", φ_max = ∅ over planar regions (paper Table I, Position).
class PositionResourceKind final : public ResourceKind {
 public:
  std::string_view name() const override { return "position"; }
  std::string_view codomain() const override { return "SE(2) regions"; }
  bool needs_capacity() const override { return false; }
  ResourceValue identity() const override { return Region::everywhere(); }
  std::string_view compose_symbol() const override { return "∩"; }
  ResourceValue compose(const ResourceValue& a, const ResourceValue& b) const override;
  bool fits(const ResourceValue& total, const ResourceValue& capacity) const override;
  Result<ResourceValue> capacity_from(std::optional<double> number) const override;
  Status check_value(const ResourceValue& value) const override;
  std::string describe(const ResourceValue& value) const override;
};

// The kinds known to a runtime, by name. Built-ins: bandwidth (Mb/s), cpu (cores),
// energy (W, a power budget), position.
class ResourceKindRegistry {
 public:
  static ResourceKindRegistry with_builtins();
  Status add(std::shared_ptr<const ResourceKind> kind);
  std::shared_ptr<const ResourceKind> find(std::string_view name) const;
  std::vector<std::string> names() const;

 private:
  std::map<std::string, std::shared_ptr<const ResourceKind>, std::less<>> kinds_;
};

}  // namespace comutar
