#include "model/resource_ledger.hpp"

#include <algorithm>
#include <set>

namespace comutar {
namespace {

// φ(t) of one demand, checked against its kind; the error says why it is unusable.
Result<ResourceValue> evaluate(const Demand& d, const ResourceKind& kind, Time t) {
  ResourceValue v;
  try {
    v = d.phi(t);
  } catch (const std::exception& e) {
    return Error(ErrorCode::kPluginError, std::string("threw: ") + e.what());
  } catch (...) {
    return Error(ErrorCode::kPluginError, "threw");
  }
  Status s = kind.check_value(v);
  if (!s.ok()) return s.error();
  return v;
}

}  // namespace

void Admission::merge(Admission other) {
  refusals.insert(refusals.end(), other.refusals.begin(), other.refusals.end());
  explanations.insert(explanations.end(), other.explanations.begin(), other.explanations.end());
}

Status ResourceLedger::add_resource(std::string name, std::shared_ptr<const ResourceKind> kind,
                                    ResourceValue capacity) {
  if (!kind) return Error(ErrorCode::kInvalidArgument, "resource '" + name + "' has no kind");
  if (resources_.count(name) != 0) {
    return Error(ErrorCode::kAlreadyExists, owner_ + " already has a resource named '" + name + "'");
  }
  if (kind->needs_capacity()) COMUTAR_RETURN_IF_ERROR(kind->check_value(capacity));
  resources_.emplace(std::move(name), Entry{std::move(kind), std::move(capacity)});
  return {};
}

std::shared_ptr<const ResourceKind> ResourceLedger::kind_of(std::string_view name) const {
  auto it = resources_.find(name);
  return it == resources_.end() ? nullptr : it->second.kind;
}

Admission ResourceLedger::check(const std::vector<Demand>& extra, Time t) const {
  Admission out;
  std::set<std::string, std::less<>> touched;
  for (const Demand& d : extra) {
    if (resources_.find(d.resource) == resources_.end()) {
      out.refusals.push_back(d.holder + " needs resource '" + d.resource + "' which " + owner_ + " does not have");
    } else {
      touched.insert(d.resource);
    }
  }
  for (const std::string& name : touched) {
    const Entry& entry = resources_.find(name)->second;
    const ResourceKind& kind = *entry.kind;
    ResourceValue total = kind.identity();
    std::string terms;
    bool malformed = false;
    auto add = [&](const Demand& d, bool proposed) {
      auto v = evaluate(d, kind, t);
      if (!v) {
        const std::string where = d.holder + " on " + name + "@" + owner_;
        out.refusals.push_back(v.error().code() == ErrorCode::kPluginError ? "φ of " + where + " " + v.error().message()
                                                                           : where + ": " + v.error().message());
        malformed = true;
        return;
      }
      total = kind.compose(total, *v);
      if (!terms.empty()) terms += " " + std::string(kind.compose_symbol()) + " ";
      terms += kind.describe(*v) + " [" + (proposed ? "+" : "") + d.holder + "]";
    };
    for (const Demand& d : demands_) {
      if (d.resource == name) add(d, false);
    }
    for (const Demand& d : extra) {
      if (d.resource == name) add(d, true);
    }
    if (malformed) continue;
    const bool fits = kind.fits(total, entry.capacity);
    std::string line = name + "@" + owner_ + ": " + terms + " = " + kind.describe(total);
    line += kind.needs_capacity() ? (fits ? " ≤ " : " > ") + kind.describe(entry.capacity)
                                  : std::string(fits ? " ≠ ∅" : "");
    out.explanations.push_back(line);
    if (!fits) out.refusals.push_back(line);
  }
  return out;
}

Status ResourceLedger::reserve(std::vector<Demand> demands, Time t) {
  Admission a = check(demands, t);
  if (!a.admitted()) {
    std::string why;
    for (const auto& r : a.refusals) why += (why.empty() ? "" : "; ") + r;
    return Error(ErrorCode::kResourceExceeded, why);
  }
  for (auto& d : demands) demands_.push_back(std::move(d));
  return {};
}

std::size_t ResourceLedger::release(std::string_view holder) {
  const auto before = demands_.size();
  demands_.erase(std::remove_if(demands_.begin(), demands_.end(), [&](const Demand& d) { return d.holder == holder; }),
                 demands_.end());
  return before - demands_.size();
}

std::optional<ResourceValue> ResourceLedger::load(std::string_view resource, Time t,
                                                  const std::set<std::string>& excluding) const {
  auto it = resources_.find(resource);
  if (it == resources_.end()) return std::nullopt;
  const ResourceKind& kind = *it->second.kind;
  ResourceValue total = kind.identity();
  for (const Demand& d : demands_) {
    if (d.resource != resource || excluding.count(d.holder) != 0) continue;
    // A φ that throws or misbehaves was refused at admission; if it starts later, it adds nothing.
    if (auto v = evaluate(d, kind, t)) total = kind.compose(total, *v);
  }
  return total;
}

std::vector<ResourceUsage> ResourceLedger::usage(Time t) const {
  std::vector<ResourceUsage> out;
  for (const auto& [name, entry] : resources_) {
    out.push_back({name, std::string(entry.kind->name()), entry.capacity, *load(name, t)});
  }
  return out;
}

std::vector<ResourceLedger::Hold> ResourceLedger::holds(Time t) const {
  std::vector<Hold> out;
  for (const Demand& d : demands_) {
    auto it = resources_.find(d.resource);
    if (it == resources_.end()) continue;
    if (auto v = evaluate(d, *it->second.kind, t)) out.push_back({d.holder, d.resource, std::move(*v)});
  }
  return out;
}

std::vector<std::string> ResourceLedger::holders() const {
  std::set<std::string> s;
  for (const Demand& d : demands_) s.insert(d.holder);
  return {s.begin(), s.end()};
}

}  // namespace comutar
