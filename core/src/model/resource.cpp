#include "comutar/resource.hpp"
#include "model/format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "comutar/constraint.hpp"

namespace comutar {
namespace {

bool finite_box(const Aabb& b) {
  return std::isfinite(b.x0) && std::isfinite(b.x1) && std::isfinite(b.y0) && std::isfinite(b.y1);
}

}  // namespace

std::string ResourceRef::describe() const {
  switch (owner) {
    case ResourceOwner::kSelf: return resource + " (own robot)";
    case ResourceOwner::kRobot: return resource + " on robot " + robot;
    case ResourceOwner::kEnvironment: return resource + " (environment)";
  }
  return resource;
}

// ---- Region ----------------------------------------------------------------------------------

Region Region::nowhere() {
  Region r;
  r.nowhere_ = true;
  return r;
}

Region Region::box(double x0, double x1, double y0, double y1) {
  Region r;
  r.bounds_ = Aabb{x0, x1, y0, y1};
  return r;
}

Region& Region::keep_out(Disc disc) {
  keep_out_.push_back(disc);
  return *this;
}

Region Region::intersect(const Region& other) const {
  if (nowhere_ || other.nowhere_) return nowhere();
  Region r;
  if (bounds_ && other.bounds_) {
    r.bounds_ = Aabb{std::max(bounds_->x0, other.bounds_->x0), std::min(bounds_->x1, other.bounds_->x1),
                     std::max(bounds_->y0, other.bounds_->y0), std::min(bounds_->y1, other.bounds_->y1)};
  } else {
    r.bounds_ = bounds_ ? bounds_ : other.bounds_;
  }
  r.keep_out_ = keep_out_;
  r.keep_out_.insert(r.keep_out_.end(), other.keep_out_.begin(), other.keep_out_.end());
  return r;
}

bool Region::contains(double x, double y) const {
  if (nowhere_) return false;
  if (bounds_ && (x < bounds_->x0 || x > bounds_->x1 || y < bounds_->y0 || y > bounds_->y1)) return false;
  return std::none_of(keep_out_.begin(), keep_out_.end(), [&](const Disc& d) {
    return (x - d.x) * (x - d.x) + (y - d.y) * (y - d.y) < d.radius * d.radius;
  });
}

double Region::outside_by(double x, double y) const {
  if (nowhere_) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  if (bounds_) {
    const double dx = std::max({bounds_->x0 - x, 0.0, x - bounds_->x1});
    const double dy = std::max({bounds_->y0 - y, 0.0, y - bounds_->y1});
    worst = std::hypot(dx, dy);
  }
  for (const Disc& d : keep_out_) worst = std::max(worst, d.radius - std::hypot(x - d.x, y - d.y));
  return worst;
}

double Region::clearance(double x, double y) const {
  if (!contains(x, y)) return 0.0;
  double clear = std::numeric_limits<double>::infinity();
  if (bounds_) clear = std::min({x - bounds_->x0, bounds_->x1 - x, y - bounds_->y0, bounds_->y1 - y});
  for (const Disc& d : keep_out_) clear = std::min(clear, std::hypot(x - d.x, y - d.y) - d.radius);
  return std::max(0.0, clear);
}

bool Region::empty() const {
  if (nowhere_) return true;
  if (!bounds_) return false;  // the plane minus finitely many discs is never empty
  const Aabb& b = *bounds_;
  if (!(b.x1 >= b.x0 && b.y1 >= b.y0)) return true;
  constexpr int kGrid = 64;
  for (int i = 0; i <= kGrid; ++i) {
    for (int j = 0; j <= kGrid; ++j) {
      const double x = b.x0 + (b.x1 - b.x0) * i / kGrid;
      const double y = b.y0 + (b.y1 - b.y0) * j / kGrid;
      if (contains(x, y)) return false;
    }
  }
  return true;
}

std::string Region::describe() const {
  if (empty()) return "∅";
  std::string s = bounds_ ? "[" + format_number(bounds_->x0) + ":" + format_number(bounds_->x1) + ", " + format_number(bounds_->y0) + ":" +
                                format_number(bounds_->y1) + "]"
                          : std::string("plane");
  if (!keep_out_.empty()) s += " minus " + std::to_string(keep_out_.size()) + " disc(s)";
  return s;
}

// ---- Scalar kinds ------------------------------------------------------------------------------

ScalarResourceKind::ScalarResourceKind(std::string name, std::string unit, std::string codomain)
    : name_(std::move(name)), unit_(std::move(unit)), codomain_(std::move(codomain)) {}

ResourceValue ScalarResourceKind::compose(const ResourceValue& a, const ResourceValue& b) const {
  return std::get<double>(a) + std::get<double>(b);
}

bool ScalarResourceKind::fits(const ResourceValue& total, const ResourceValue& capacity) const {
  // A relative tolerance so that 0.1 + 0.2 fits a capacity of 0.3.
  const double t = std::get<double>(total);
  const double c = std::get<double>(capacity);
  return t <= c + 1e-9 * std::max(1.0, std::abs(c));
}

Result<ResourceValue> ScalarResourceKind::capacity_from(std::optional<double> number) const {
  if (!number) return Error(ErrorCode::kInvalidArgument, "a " + name_ + " resource needs a capacity");
  if (!std::isfinite(*number)) return Error(ErrorCode::kInvalidArgument, "capacity is not a finite number");
  if (*number < 0) return Error(ErrorCode::kInvalidArgument, "capacity " + format_number(*number) + " is negative");
  return ResourceValue(*number);
}

Status ScalarResourceKind::check_value(const ResourceValue& value) const {
  const double* v = std::get_if<double>(&value);
  if (v == nullptr) return Error(ErrorCode::kInvalidArgument, name_ + " demand is not a number");
  if (!std::isfinite(*v)) return Error(ErrorCode::kInvalidArgument, name_ + " demand is not finite");
  if (*v < 0) return Error(ErrorCode::kInvalidArgument, name_ + " demand " + format_number(*v) + " is negative");
  return {};
}

std::string ScalarResourceKind::describe(const ResourceValue& value) const {
  const double* v = std::get_if<double>(&value);
  if (v == nullptr) return "<not a number>";
  return unit_.empty() ? format_number(*v) : format_number(*v) + " " + unit_;
}

// ---- Position kind -----------------------------------------------------------------------------

ResourceValue PositionResourceKind::compose(const ResourceValue& a, const ResourceValue& b) const {
  return std::get<Region>(a).intersect(std::get<Region>(b));
}

bool PositionResourceKind::fits(const ResourceValue& total, const ResourceValue& /*capacity is ∅*/) const {
  return !std::get<Region>(total).empty();
}

Result<ResourceValue> PositionResourceKind::capacity_from(std::optional<double> number) const {
  if (number) return Error(ErrorCode::kInvalidArgument, "the position resource takes no capacity (φ_max is ∅)");
  return ResourceValue(Region::nowhere());
}

Status PositionResourceKind::check_value(const ResourceValue& value) const {
  const Region* r = std::get_if<Region>(&value);
  if (r == nullptr) return Error(ErrorCode::kInvalidArgument, "position demand is not a region");
  if (r->bounds() && !finite_box(*r->bounds())) {
    return Error(ErrorCode::kInvalidArgument, "position demand has a non-finite bound");
  }
  for (const Disc& d : r->keep_out_discs()) {
    if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.radius) || d.radius < 0) {
      return Error(ErrorCode::kInvalidArgument, "position demand has a malformed keep-out disc");
    }
  }
  return {};
}

std::string PositionResourceKind::describe(const ResourceValue& value) const {
  const Region* r = std::get_if<Region>(&value);
  return r == nullptr ? "<not a region>" : r->describe();
}

// ---- Registry ----------------------------------------------------------------------------------

ResourceKindRegistry ResourceKindRegistry::with_builtins() {
  ResourceKindRegistry r;
  (void)r.add(std::make_shared<ScalarResourceKind>("bandwidth", "Mb/s", "R+ (Mb/s)"));
  (void)r.add(std::make_shared<ScalarResourceKind>("cpu", "cores", "R+ (cores)"));
  (void)r.add(std::make_shared<ScalarResourceKind>("energy", "W", "R+ (W, power budget)"));
  (void)r.add(std::make_shared<PositionResourceKind>());
  return r;
}

Status ResourceKindRegistry::add(std::shared_ptr<const ResourceKind> kind) {
  if (!kind) return Error(ErrorCode::kInvalidArgument, "null resource kind");
  std::string name(kind->name());
  if (name.empty()) return Error(ErrorCode::kInvalidArgument, "resource kind without a name");
  if (kinds_.count(name) != 0) {
    return Error(ErrorCode::kAlreadyExists, "resource kind '" + name + "' is already registered");
  }
  kinds_.emplace(std::move(name), std::move(kind));
  return {};
}

std::shared_ptr<const ResourceKind> ResourceKindRegistry::find(std::string_view name) const {
  auto it = kinds_.find(name);
  return it == kinds_.end() ? nullptr : it->second;
}

std::vector<std::string> ResourceKindRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, kind] : kinds_) out.push_back(name);
  return out;
}

}  // namespace comutar
