// libFuzzer harness: world files (sim/include/comutar/sim/world.hpp).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "comutar/sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<comutar::sim::WorldIssue> issues;
  auto w = comutar::sim::parse_world(text, &issues);
  if (!w && w.error().message().empty()) __builtin_trap();
  return 0;
}
