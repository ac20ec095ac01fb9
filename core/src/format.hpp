// Numbers in messages: the shortest form a person reads back (0.1, 100, 1e-06), one place for it.
#pragma once

#include <sstream>
#include <string>

namespace comutar {

inline std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace comutar
