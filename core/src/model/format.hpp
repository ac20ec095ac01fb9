// Numbers in messages: the shortest form a person reads back (0.1, 100, 1e-06), one place for it.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>

namespace comutar {

inline std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Fixed-point with `digits` decimals, for log lines ("t=9.6", "cost 16.00").
inline std::string format_fixed(double v, int digits = 1) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace comutar
