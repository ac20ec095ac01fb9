// `comutar robots`: who is on a DDS domain, with their resources and actions, and robot ids
// announced twice (exit 3).
#include "commands.hpp"

#include <chrono>
#include <iostream>
#include <thread>

namespace comutar::cli {

int robots(const DomainOptions& domain) {
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  auto plane = open_plane(domain, types, "comutar-cli");
  if (!plane) {
    std::cerr << "error: " << plane.error().message() << "\n";
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(domain.wait));
  auto seen = (*plane)->robots();
  std::cout << seen.size() << " robot(s) on domain " << domain.domain << "\n";
  for (const auto& r : seen) {
    std::cout << r.robot_id << (r.version.empty() ? "" : " (comutar " + r.version + ")") << "\n";
    for (const auto& res : r.resources) {
      std::cout << "  resource " << res.name << " (" << res.kind << ")";
      if (res.capacity) std::cout << " capacity " << *res.capacity;
      std::cout << "\n";
    }
    for (const auto& a : r.actions) {
      std::cout << "  action " << a.instance << " (" << a.action << ")";
      for (const auto& t : a.output_types) std::cout << " -> " << t;
      for (const auto& t : a.tasks) std::cout << " [task " << t << "]";
      std::cout << "\n";
    }
  }
  // A second participant announcing an id another holds: refused, and said here (two robots
  // started with one manifest, or a participant posing as a robot).
  const auto conflicts = (*plane)->presence_conflicts();
  for (const auto& c : conflicts) {
    std::cout << "conflict: robot id " << c.robot << " is announced by participant " << c.holder
              << " and again by participant " << c.refused << " (refused while the first is on the domain)\n";
  }
  return conflicts.empty() ? 0 : 3;
}

}  // namespace comutar::cli
