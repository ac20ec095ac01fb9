// `comutar dispatcher`: the task service as its own process (docs/dispatcher.md).
#include <cctype>
#include <atomic>
#include <csignal>
#include <fstream>
#include <iostream>
#include <mutex>

#include "commands.hpp"
#include "dispatch/dashboard.hpp"
#include "dispatch/dispatcher.hpp"
#include "dispatch/fleet_view.hpp"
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

// The HTTP side: the fleet view, the dashboard and the API (members go in reverse order: the
// API first, then what it serves).
struct Web {
  std::unique_ptr<FleetView> fleet;
  std::unique_ptr<Dashboard> dashboard;
  std::unique_ptr<HttpApi> api;
  bool dashboard_files = false;
  std::filesystem::path web_dir;
};

Result<Web> start_web(DataPlane& plane, Dispatcher& d, const InformationTypeRegistry& types,
                      const DispatcherCommandOptions& options) {
  Web web;
  DashboardOptions o;
  o.web_dir = options.web.empty() ? default_web_dir() : options.web;
  web.dashboard_files = !o.web_dir.empty();
  web.web_dir = o.web_dir;
  if (!options.world.empty()) {
    std::ifstream in(options.world);
    auto world = nlohmann::json::parse(in, nullptr, false);
    if (world.is_discarded() || !world.is_object()) {
      return Error(ErrorCode::kInvalidArgument, "--world " + options.world.string() + ": not a JSON object (a world file)");
    }
    o.world = std::move(world);
  }
  COMUTAR_ASSIGN_OR_RETURN(web.fleet, FleetView::start(plane, types, options.id + "-dashboard"));
  web.dashboard = std::make_unique<Dashboard>(d, web.fleet.get(), std::move(o));
  HttpOptions h;
  h.host = options.http_host;
  h.port = options.http_port;
  h.token = options.http_token;
  h.dashboard = web.dashboard.get();
  COMUTAR_ASSIGN_OR_RETURN(web.api, HttpApi::start(d, h));
  return web;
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
  Web web;
  if (options.http_port >= 0) {
    auto started = start_web(**plane, **d, types, options);
    if (!started) {
      std::cerr << "error: " << started.error().message() << "\n";
      return 1;
    }
    web = std::move(*started);
  }
  const std::unique_ptr<HttpApi>& http = web.api;
  {
    std::lock_guard<std::mutex> lock(out);
    std::cout << "[" << options.id << "] on domain " << domain.domain << ", store " << options.store.string() << " ("
              << kept << " task(s)), mission time " << format_fixed((*d)->now()) << " s"
              << (options.sim_clock ? " (the simulator's, from rt/clock)" : "");
    if (http) {
      std::cout << ", HTTP on http://" << options.http_host << ":" << http->port() << "/ (dashboard "
                << (web.dashboard_files ? "from " + web.web_dir.string() : "files not found: the API only") << "; "
                << (options.http_token.empty() ? "read-only, no --http-token" : "submit and cancel with the token") << ")";
    }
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
