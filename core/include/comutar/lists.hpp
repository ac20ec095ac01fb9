// Lists as action parameters. A parameter is a bool, a number or a text; a list (waypoints, a
// polygon, per-beam gains) is a text parameter in one documented form, parsed in `configure`:
//   numbers: "0.5 1 2.5" or "0.5, 1, 2.5"
//   points:  "x y; x y; ..." (or "x,y; x,y"), e.g. "-4 -4; 4 -4; 4 4"
// Header-only. A malformed list is an error that says where, for configure to return (and
// `comutar validate` to report).
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "comutar/result.hpp"
#include "comutar/types.hpp"

namespace comutar {

// Finite numbers separated by spaces and/or commas; an empty text is an empty list.
inline Result<std::vector<double>> parse_numbers(std::string_view text) {
  std::vector<double> out;
  const std::string s(text);
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == ',' || s[i] == '\t')) ++i;
    if (i == s.size()) break;
    const char* begin = s.c_str() + i;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end == begin || !std::isfinite(v) ||
        (*end != '\0' && *end != ' ' && *end != ',' && *end != '\t')) {
      std::size_t stop = i;
      while (stop < s.size() && s[stop] != ' ' && s[stop] != ',') ++stop;
      return Error(ErrorCode::kInvalidArgument,
                   "'" + s.substr(i, stop - i) + "' (at character " + std::to_string(i + 1) + ") is not a finite number");
    }
    out.push_back(v);
    i = static_cast<std::size_t>(end - s.c_str());
  }
  return out;
}

// Points "x y; x y; ..." (theta 0); each point must have exactly two numbers.
inline Result<std::vector<Pose2D>> parse_points(std::string_view text) {
  std::vector<Pose2D> out;
  if (text.find_first_not_of(" \t") == std::string_view::npos) return out;
  std::size_t start = 0;
  for (std::size_t n = 1; start <= text.size(); ++n) {
    const std::size_t semi = text.find(';', start);
    const std::string_view part = text.substr(start, semi == std::string_view::npos ? std::string_view::npos : semi - start);
    auto numbers = parse_numbers(part);
    if (!numbers) return Error(numbers.error().code(), "point " + std::to_string(n) + ": " + numbers.error().message());
    if (numbers->empty() && semi == std::string_view::npos && !out.empty()) break;  // a trailing ';'
    if (numbers->size() != 2) {
      return Error(ErrorCode::kInvalidArgument, "point " + std::to_string(n) + " has " +
                                                    std::to_string(numbers->size()) + " numbers, not 2 (\"x y; x y\")");
    }
    out.push_back({(*numbers)[0], (*numbers)[1], 0.0});
    if (semi == std::string_view::npos) break;
    start = semi + 1;
  }
  return out;
}

}  // namespace comutar
