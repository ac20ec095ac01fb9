// libFuzzer harness: robot manifests, scenario manifests and task entries (core/src/manifest),
// as they come in files and over the task service. The first byte picks the parser. Whatever the
// bytes, the parser returns a manifest or issues; it never crashes, hangs or throws.
#include <cstddef>
#include <cstdint>
#include <string>

#include "manifest/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 3) {
    case 0: {
      auto r = comutar::parse_robot_manifest(text, "fuzz/robot.json");
      if (!r.ok() && r.errors.empty()) __builtin_trap();  // a refusal always says why
      break;
    }
    case 1:
      (void)comutar::parse_scenario_manifest(text, "/nonexistent/fuzz/scenario.json");
      break;
    default:
      (void)comutar::parse_task_entry(text);
      break;
  }
  return 0;
}
