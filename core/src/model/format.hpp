// Numbers in messages: the shortest form a person reads back (0.1, 100, 1e-06), one place for it;
// and text from elsewhere clipped before it is logged.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>
#include <string_view>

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

// Text a peer sent, as a log line may hold it: at most `max` bytes, then how long it was. A peer
// that sends 1 MB queries must not write 1 MB log lines (issue #17).
inline std::string clipped(std::string_view text, std::size_t max = 200) {
  if (text.size() <= max) return std::string(text);
  return std::string(text.substr(0, max)) + "... (" + std::to_string(text.size()) + " bytes in all)";
}

}  // namespace comutar
