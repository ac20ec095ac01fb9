#include "comutar/action.hpp"

#include <cmath>
#include <cstring>
#include <set>
#include <sstream>

#include "comutar/plugin.hpp"
#include "model/names.hpp"

namespace comutar {

const char* to_string(ParamType type) noexcept {
  switch (type) {
    case ParamType::kBool: return "boolean";
    case ParamType::kInt: return "integer";
    case ParamType::kDouble: return "number";
    case ParamType::kString: return "string";
  }
  return "unknown";
}

std::string describe(const ParamValue& value) {
  std::ostringstream os;
  std::visit(
      [&](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, bool>) {
          os << (v ? "true" : "false");
        } else if constexpr (std::is_same_v<V, std::string>) {
          os << '"' << v << '"';
        } else {
          os << v;
        }
      },
      value);
  return os.str();
}

ParamSpec ParamSpec::number(std::string name, double def, std::optional<double> min, std::optional<double> max,
                            std::string unit, std::string description) {
  return {std::move(name), ParamType::kDouble, def, min, max, std::move(unit), std::move(description)};
}

ParamSpec ParamSpec::integer(std::string name, std::int64_t def, std::optional<double> min,
                             std::optional<double> max, std::string description) {
  return {std::move(name), ParamType::kInt, def, min, max, {}, std::move(description)};
}

ParamSpec ParamSpec::flag(std::string name, bool def, std::string description) {
  return {std::move(name), ParamType::kBool, def, std::nullopt, std::nullopt, {}, std::move(description)};
}

ParamSpec ParamSpec::text(std::string name, std::string def, std::string description) {
  return {std::move(name), ParamType::kString, std::move(def), std::nullopt, std::nullopt, {},
          std::move(description)};
}

Status ParamSpec::check(const ParamValue& value) const {
  auto range_error = [&](double v) -> Status {
    // Print bounds without trailing zeros: "[0, 2]" rather than "[0.000000, 2.000000]".
    std::ostringstream clean;
    clean << v << " outside [";
    if (min) clean << *min; else clean << "-inf";
    clean << ", ";
    if (max) clean << *max; else clean << "inf";
    clean << "]";
    return Error(ErrorCode::kInvalidArgument, clean.str());
  };
  switch (type) {
    case ParamType::kBool:
      if (!std::holds_alternative<bool>(value)) break;
      return {};
    case ParamType::kString:
      if (!std::holds_alternative<std::string>(value)) break;
      return {};
    case ParamType::kInt: {
      if (!std::holds_alternative<std::int64_t>(value)) break;
      const double v = static_cast<double>(std::get<std::int64_t>(value));
      if ((min && v < *min) || (max && v > *max)) return range_error(v);
      return {};
    }
    case ParamType::kDouble: {
      double v = 0.0;
      if (const auto* d = std::get_if<double>(&value)) {
        v = *d;
      } else if (const auto* i = std::get_if<std::int64_t>(&value)) {
        v = static_cast<double>(*i);
      } else {
        break;
      }
      if (!std::isfinite(v)) return Error(ErrorCode::kInvalidArgument, "not a finite number");
      if ((min && v < *min) || (max && v > *max)) return range_error(v);
      return {};
    }
  }
  return Error(ErrorCode::kInvalidArgument, std::string(type == ParamType::kInt ? "expected an " : "expected a ") +
                                                to_string(type) + ", got " + describe(value));
}

const ParamSpec* ActionManifest::find_param(std::string_view param) const {
  for (const auto& p : params) {
    if (p.name == param) return &p;
  }
  return nullptr;
}

Status ActionManifest::check() const {
  if (name.empty()) return Error(ErrorCode::kInvalidArgument, "action manifest without a name");
  auto unique = [&](const auto& items, const char* what) -> Status {
    std::set<std::string> seen;
    for (const auto& item : items) {
      if (item.name.empty()) return Error(ErrorCode::kInvalidArgument, name + ": " + what + " without a name");
      if (!seen.insert(item.name).second) {
        return Error(ErrorCode::kAlreadyExists, name + ": duplicate " + what + " '" + item.name + "'");
      }
    }
    return {};
  };
  COMUTAR_RETURN_IF_ERROR(unique(inputs, "input"));
  COMUTAR_RETURN_IF_ERROR(unique(outputs, "output"));
  for (const Port& out : outputs) {  // a token of the output's topic, rt/<robot>/<instance>/<port>
    if (Status ok = check_ros2_token("output port", out.name); !ok.ok()) {
      return Error(ErrorCode::kInvalidArgument, name + ": " + ok.message());
    }
  }
  COMUTAR_RETURN_IF_ERROR(unique(params, "parameter"));
  for (const auto& p : params) {
    Status s = p.check(p.default_value);
    if (!s.ok()) {
      return Error(ErrorCode::kInvalidArgument, name + ": default of parameter '" + p.name + "': " + s.message());
    }
  }
  for (const auto& c : constraints) {
    if (c.resource.empty() || c.kind.empty()) {
      return Error(ErrorCode::kInvalidArgument, name + ": a constraint declaration needs a resource and a kind");
    }
  }
  return {};
}

const ParamValue& Parameters::at(std::string_view name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::logic_error("undeclared parameter '" + std::string(name) + "'");
  return it->second;
}

double Parameters::number(std::string_view name) const {
  const ParamValue& v = at(name);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  throw std::logic_error("parameter '" + std::string(name) + "' is not a number");
}

std::int64_t Parameters::integer(std::string_view name) const {
  const ParamValue& v = at(name);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  throw std::logic_error("parameter '" + std::string(name) + "' is not an integer");
}

bool Parameters::flag(std::string_view name) const {
  const ParamValue& v = at(name);
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  throw std::logic_error("parameter '" + std::string(name) + "' is not a boolean");
}

const std::string& Parameters::text(std::string_view name) const {
  const ParamValue& v = at(name);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  throw std::logic_error("parameter '" + std::string(name) + "' is not a string");
}

namespace detail {

int run_registration(void (*body)(PluginRegistrar&), PluginRegistrar* registrar, char* error,
                     std::size_t error_size) noexcept {
  auto report = [&](const char* what) {
    if (error != nullptr && error_size > 0) {
      std::strncpy(error, what, error_size - 1);
      error[error_size - 1] = '\0';
    }
  };
  if (registrar == nullptr) {
    report("null registrar");
    return 1;
  }
  try {
    body(*registrar);
    return 0;
  } catch (const std::exception& e) {
    report(e.what());
  } catch (...) {
    report("unknown exception");
  }
  return 1;
}

}  // namespace detail
}  // namespace comutar
