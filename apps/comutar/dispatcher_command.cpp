// `comutar dispatcher`: the task service as its own process (docs/dispatcher.md).
#include <cctype>
#include <atomic>
#include <csignal>
#include <iostream>
#include <mutex>

#include "commands.hpp"
#include "dispatch/dispatcher.hpp"
#include "dispatch/http_api.hpp"
#include "model/format.hpp"

namespace comutar::cli {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

DispatcherOptions options_of(const DispatcherCommandOptions& options) {
  DispatcherOptions o;
  o.id = options.id;
  o.supervision.fail_after = options.fail_after;
  o.supervision.give_up_after = options.give_up_after;
  o.supervision.stale_after = options.stale_after;
  o.market.holder_lease = options.holder_lease;
  o.supervision.min_progress = options.min_progress;
  o.supervision.multitask = options.multitask;
  o.priority = options.priority;
  o.lease = options.lease;
  o.log_steps = !options.quiet_steps;
  o.sim_clock = options.sim_clock;
  o.expect = options.expect;
  if (!o.expect.empty()) o.settle_max = options.expect_wait;  // how long to wait for robots, restored ones too
  return o;
}

}  // namespace

int dispatcher(const DomainOptions& domain, const DispatcherCommandOptions& options) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (auto name = name_on_market(domain, options.id); !name || *name != options.id) {
    std::cerr << "error: " << (!name ? name.error().message()
                                     : "--id " + options.id + ": under DDS Security a dispatcher is named by its certificate: '" +
                                           *name + "' (" + domain.security + "); pass --id " + *name)
              << "\n";
    return 1;
  }
  auto store = TaskStore::open(options.store);
  if (!store) {
    std::cerr << "error: " << store.error().message() << "\n";
    return 1;
  }
  const std::size_t kept = (*store)->count();
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  auto plane = open_plane(domain, types, "comutar-" + options.id);
  if (!plane) {
    std::cerr << "error: " << plane.error().message() << "\n";
    return 1;
  }
  // A ROS 2 node: its id with what a ROS 2 name may not hold made '_'.
  std::string node = options.id;
  for (char& c : node) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0) c = '_';
  }
  if (node.empty() || std::isdigit(static_cast<unsigned char>(node.front())) != 0) node = "dispatcher_" + node;
  if (Status s = (*plane)->advertise_ros_node(node, "/"); !s.ok()) {
    std::cerr << "error: " << s.message() << "\n";
    return 1;
  }
  auto d = Dispatcher::open(**plane, std::move(*store), options_of(options));
  if (!d) {
    std::cerr << "error: " << d.error().message() << "\n";
    return 1;
  }
  std::mutex out;
  (*d)->on_log([&out, &options](const std::string& line) {
    std::lock_guard<std::mutex> lock(out);
    std::cout << "[" << options.id << "] " << line << "\n" << std::flush;
  });
  std::unique_ptr<HttpApi> http;
  if (options.http_port >= 0) {
    auto api = HttpApi::start(**d, options.http_host, options.http_port);
    if (!api) {
      std::cerr << "error: " << api.error().message() << "\n";
      return 1;
    }
    http = std::move(*api);
  }
  {
    std::lock_guard<std::mutex> lock(out);
    std::cout << "[" << options.id << "] on domain " << domain.domain << ", store " << options.store.string() << " ("
              << kept << " task(s)), mission time " << format_fixed((*d)->now()) << " s"
              << (options.sim_clock ? " (the simulator's, from rt/clock)" : "");
    if (http) std::cout << ", HTTP on http://" << options.http_host << ":" << http->port() << "/api/tasks";
    std::cout << "\n" << std::flush;
  }
  Status s = (*d)->run(g_stop);
  if (!s.ok()) {
    std::cerr << "error: " << s.message() << "\n";
    return 1;
  }
  std::lock_guard<std::mutex> lock(out);
  std::cout << "[" << options.id << "] stopped; every task and step is in " << options.store.string() << "\n";
  return 0;
}

}  // namespace comutar::cli
