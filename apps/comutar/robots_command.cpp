// `comutar robots`: who is on a DDS domain, with their resources and actions.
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
  return 0;
}

}  // namespace comutar::cli
