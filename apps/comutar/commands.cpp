#include "commands.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "allocation/auction.hpp"
#include "comutar/types.hpp"
#include "dataplane/connection_qos.hpp"
#include "distributed/dds_market.hpp"
#include "plugin/describe.hpp"
#include "embedded/embedded_runtime.hpp"
#include "manifest/manifest.hpp"
#include "plugin/plugin_loader.hpp"
#include "dataplane/query_service.hpp"
#include "simhost/sim_server.hpp"
#include "simhost/sim_run.hpp"

namespace comutar::cli {
namespace {

namespace fs = std::filesystem;

// Search order: --plugin-path, the manifest's plugin_paths (added later), $COMUTAR_PLUGIN_PATH,
// then the plugins shipped with this executable (build tree or install tree).
void add_search_paths(PluginLoader& loader, const CommonOptions& common) {
  for (const auto& p : common.plugin_paths) loader.add_search_path(p);
}

}  // namespace

fs::path shipped_plugin_dir(const CommonOptions& common) {
  std::error_code ec;
  fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (ec) exe = fs::absolute(common.executable);
  // The build tree mirrors the install tree: bin/comutar and <libdir>/comutar/plugins/.
  const fs::path dir = (exe.parent_path() / COMUTAR_PLUGIN_DIR_FROM_BIN).lexically_normal();
  return fs::is_directory(dir, ec) ? dir : fs::path();
}

void add_shipped_plugin_path(PluginLoader& loader, const CommonOptions& common) {
  const fs::path dir = shipped_plugin_dir(common);
  if (!dir.empty()) loader.add_search_path(dir);
}

namespace {

std::string read_text(const fs::path& file, bool& ok) {
  std::ifstream in(file);
  ok = static_cast<bool>(in);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void print_issues(const std::vector<ManifestIssue>& issues) {
  for (const auto& i : issues) std::cerr << "error: " << i.to_string() << "\n";
}

// Loads a robot's plugins and checks it against them; returns the number of problems.
std::size_t check_robot(const RobotManifest& robot, PluginLoader& loader, Catalog& catalog) {
  std::size_t problems = 0;
  for (const auto& dir : plugin_search_paths(robot)) loader.add_search_path(dir);
  for (const auto& plugin : robot.plugins) {
    auto info = loader.load(plugin);
    if (!info) {
      std::cerr << "error: " << robot.source.string() << ": robot " << robot.id << ": " << info.error().message() << "\n";
      ++problems;
    }
  }
  auto issues = check_against_catalog(robot, catalog);
  print_issues(issues);
  return problems + issues.size();
}

}  // namespace

int validate(const CommonOptions& common, const ValidateOptions& options) {
  bool readable = false;
  const std::string text = read_text(options.manifest, readable);
  if (!readable) {
    std::cerr << "error: cannot open " << options.manifest << "\n";
    return 2;
  }
  Catalog catalog;
  PluginLoader loader(catalog);
  add_search_paths(loader, common);
  const std::string kind = detect_manifest_kind(text);
  std::size_t problems = 0;
  if (kind == "scenario") {
    auto scenario = parse_scenario_manifest(text, options.manifest);
    if (!scenario.ok()) {
      print_issues(scenario.errors);
      return 1;
    }
    add_shipped_plugin_path(loader, common);
    for (const auto& place : scenario.value->robots) problems += check_robot(place.robot, loader, catalog);
    if (problems == 0) {
      std::cout << "ok: scenario " << scenario.value->name << " (" << scenario.value->robots.size() << " robots, "
                << scenario.value->tasks.size() << " tasks, " << scenario.value->script.size() << " script steps)\n";
    }
  } else {
    auto robot = parse_robot_manifest(text, options.manifest);
    if (!robot.ok()) {
      print_issues(robot.errors);
      return 1;
    }
    add_shipped_plugin_path(loader, common);
    problems = check_robot(*robot.value, loader, catalog);
    if (problems == 0) {
      std::cout << "ok: robot " << robot.value->id << " (" << robot.value->actions.size() << " actions, "
                << robot.value->resources.size() << " resources)\n";
    }
  }
  return problems == 0 ? 0 : 1;
}

int plugin_info(const CommonOptions& common, const PluginInfoOptions& options) {
  Catalog catalog;
  PluginLoader loader(catalog);
  add_search_paths(loader, common);
  add_shipped_plugin_path(loader, common);
  auto info = loader.load(options.plugin);
  if (!info) {
    std::cerr << "error: " << info.error().to_string() << "\n";
    return 1;
  }
  std::cout << describe_plugin(*info, catalog) << "\n";
  return 0;
}

int demo(const CommonOptions& common, const DemoOptions& options) {
  auto scenario = load_scenario_manifest(options.scenario);
  if (!scenario.ok()) {
    print_issues(scenario.errors);
    return 1;
  }
  Catalog catalog;
  PluginLoader loader(catalog);
  add_search_paths(loader, common);
  add_shipped_plugin_path(loader, common);
  auto runtime = EmbeddedRuntime::create(*scenario.value, loader, catalog);
  if (!runtime) {
    std::cerr << "error: " << runtime.error().message() << "\n";
    return 1;
  }
  auto& rt = **runtime;
  std::cout << "scenario " << scenario.value->name << ": " << scenario.value->description << "\n\n";
  for (const auto& info : loader.loaded()) {
    std::cout << "loaded plugin " << info.name << " (" << info.path << "): ";
    for (std::size_t i = 0; i < info.actions.size(); ++i) std::cout << (i ? ", " : "") << info.actions[i];
    std::cout << "\n";
  }
  for (const auto& robot : rt.robots()) {
    std::cout << "robot " << robot->id() << ": resources";
    for (const auto& u : robot->ledger().usage(0.0)) {
      auto kind = catalog.kinds().find(u.kind);
      std::cout << " " << u.resource << "=" << (kind->needs_capacity() ? kind->describe(u.capacity) : "SE(2)");
    }
    std::cout << "; actions";
    for (const auto& inst : robot->instances()) std::cout << " " << inst << "(" << robot->manifest_of(inst)->name << ")";
    std::cout << "\n";
  }
  for (const auto& task : scenario.value->tasks) {
    std::cout << "task " << task.id << " (" << task.kind << ", at " << task.at << " s): capable actions:";
    auto capable = rt.capable_of(task.kind);
    if (capable.empty()) std::cout << " none";
    for (const auto& [robot, inst] : capable) std::cout << " " << robot << "/" << inst;
    std::cout << "\n";
  }
  std::cout << "\nscripted admissions (Eq. 5: ⊕ of every reserved φ(t) and the new ones ≺ φ_max):\n";
  int admitted = 0;
  int refused = 0;
  rt.run_script([&](const ScriptEvent& ev) {
    const char* verb = to_string(ev.step.op);
    std::cout << "\n[t=" << ev.step.at << " s] " << verb << " " << ev.step.robot << "/" << ev.step.action << ": ";
    if (ev.step.op == ScriptOp::kRelease) {
      std::cout << (ev.ok ? "released" : "FAILED: " + ev.error) << "\n";
      return;
    }
    std::cout << (ev.ok ? (ev.step.op == ScriptOp::kActivate ? "ACTIVATED" : "ADMITTED") : "REFUSED") << "\n";
    (ev.ok ? admitted : refused)++;
    for (const auto& line : ev.admission.explanations) std::cout << "    " << line << "\n";
    for (const auto& line : ev.admission.refusals) {
      if (std::find(ev.admission.explanations.begin(), ev.admission.explanations.end(), line) ==
          ev.admission.explanations.end()) {
        std::cout << "    refused: " << line << "\n";
      }
    }
    if (!ev.error.empty()) std::cout << "    error: " << ev.error << "\n";
  });
  std::cout << "\n" << admitted << " admitted, " << refused << " refused\n";
  for (const auto& robot : rt.robots()) {
    std::cout << "final ledger of " << robot->id() << ":";
    for (const auto& holder : robot->ledger().holders()) std::cout << " " << holder;
    std::cout << "\n";
  }
  return 0;
}

int explain(const ExplainOptions& options) {
  auto q = parse_query(options.query);
  if (!q) {
    std::cerr << "error: " << q.error().message() << "\n";
    return 1;
  }
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  Status valid = q->validate(types);
  if (!valid.ok()) {
    std::cerr << "error: " << valid.message() << "\n";
    return 1;
  }
  const InformationType& type = *types.find(q->type);
  std::cout << "query      " << q->to_string() << "\n";
  std::cout << "type       " << type.name << " (" << type.idl_type << ", ~" << type.nominal_sample_bytes << " B/sample)\n";
  std::cout << "kind       " << (q->reactive() ? "reactive" : "deliberative") << ", "
            << (q->instantaneous() ? "instantaneous" : "time-extended") << "\n";
  std::cout << "φ_comm     " << q->bandwidth_mbps(type.nominal_sample_bytes) << " Mb/s\n";
  std::cout << "φ_pos      " << q->position_demand(options.sensor_range).describe() << " (sensor range "
            << options.sensor_range << " m)\n";
  std::cout << "reader QoS " << derive_reader_qos(*q, type, options.producer_rate_hz).describe() << "\n";
  return 0;
}

namespace {

Result<std::unique_ptr<DataPlane>> open_plane(const DomainOptions& d, const InformationTypeRegistry& types,
                                              const std::string& name) {
  DataPlaneOptions o;
  o.domain_id = d.domain;
  o.participant_name = name;
  return DataPlane::create(o, types);
}

void print_sample(const Sample& s) {
  std::cout << std::fixed << std::setprecision(3) << "[" << s.stamp() << "] " << s.type() << " ";
  if (const auto* p = s.get<RobotPose>()) {
    std::cout << p->robot_id << " x=" << p->pose.x << " y=" << p->pose.y << " theta=" << p->pose.theta;
  } else if (const auto* r = s.get<RangeData>()) {
    float nearest = r->range_max;
    for (float v : r->ranges) {
      if (v >= r->range_min && v < nearest) nearest = v;
    }
    std::cout << r->ranges.size() << " ranges, nearest " << nearest << " m, origin (" << r->origin.x << ", "
              << r->origin.y << ")";
  } else if (const auto* b = s.get<BoxPose>()) {
    std::cout << b->box_id << " x=" << b->pose.x << " y=" << b->pose.y << " theta=" << b->pose.theta;
  } else if (const auto* o = s.get<Obstacles>()) {
    std::cout << o->obstacles.size() << " obstacles";
  }
  std::cout << std::defaultfloat << "\n" << std::flush;
}

}  // namespace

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
    std::cout << r.robot_id << "\n";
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

namespace {

// The tasks `comutar announce` auctions: the command line's one, or a file's.
Result<std::vector<TaskSpec>> announced_tasks(const AnnounceOptions& options, const std::string& me) {
  if (options.kind.empty() == options.tasks_file.empty()) {
    return Error(ErrorCode::kInvalidArgument, "give a task kind or --tasks FILE (one of them)");
  }
  std::vector<TaskSpec> tasks;
  if (!options.tasks_file.empty()) {
    if (!options.id.empty() || !options.params.empty()) {
      return Error(ErrorCode::kInvalidArgument, "--id and -p describe a task on the command line, not --tasks");
    }
    auto file = load_tasks(options.tasks_file);
    if (!file.ok()) {
      std::string why;
      for (const auto& e : file.errors) why += "\n  " + e.to_string();
      return Error(ErrorCode::kInvalidArgument, options.tasks_file.string() + " is not a valid tasks file:" + why);
    }
    for (const TaskEntry& e : *file.value) tasks.push_back(TaskSpec{e.id, e.kind, Parameters(e.params)});
    if (tasks.empty()) return Error(ErrorCode::kInvalidArgument, options.tasks_file.string() + " has no tasks");
    return tasks;
  }
  std::map<std::string, ParamValue, std::less<>> values;
  for (const std::string& p : options.params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      return Error(ErrorCode::kInvalidArgument, "parameter '" + p + "' is not name=value");
    }
    const std::string name = p.substr(0, eq), text = p.substr(eq + 1);
    char* end = nullptr;
    const double number = std::strtod(text.c_str(), &end);
    if (text == "true" || text == "false") {
      values[name] = text == "true";
    } else if (!text.empty() && end != nullptr && *end == '\0') {
      if (text.find_first_of(".eE") == std::string::npos) {
        values[name] = static_cast<std::int64_t>(std::llround(number));
      } else {
        values[name] = number;
      }
    } else {
      values[name] = text;
    }
  }
  tasks.push_back(TaskSpec{options.id.empty() ? me : options.id, options.kind, Parameters(std::move(values))});
  return tasks;
}

}  // namespace

int announce(const DomainOptions& domain, const AnnounceOptions& options) {
  const std::string me = "cli-" + std::to_string(::getpid());
  auto tasks = announced_tasks(options, me);
  if (!tasks) {
    std::cerr << "error: " << tasks.error().message() << "\n";
    return 2;
  }
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  auto plane = open_plane(domain, types, "comutar-announce");
  if (!plane) {
    std::cerr << "error: " << plane.error().message() << "\n";
    return 1;
  }
  DdsMarketOptions mo;
  mo.bid_window = options.window;
  DdsMarket market(**plane, me, nullptr, nullptr, {}, mo);
  // Robots first: an announcement nobody hears is not an auction.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(domain.wait);
  while (market.live_robots().empty() && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (market.live_robots().empty()) {
    std::cerr << "error: no robot on domain " << domain.domain << " within " << domain.wait << " s\n";
    return 1;
  }
  // Discovery goes on: wait for `--robots` robots, or else until none has appeared for a second
  // (within the wait), then give the auction topic's endpoints time to match.
  auto known = market.live_robots().size();
  auto settled = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= give_up || (options.robots > 0 ? known >= options.robots : now >= settled)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (const auto n = market.live_robots().size(); n != known) {
      known = n;
      settled = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    }
  }
  if (options.robots > 0 && known < options.robots) {
    std::cerr << "error: " << known << " of " << options.robots << " robot(s) on domain " << domain.domain << " within "
              << domain.wait << " s\n";
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  Auctioneer auctioneer(market);
  const auto t0 = std::chrono::steady_clock::now();
  auto outs = auctioneer.run_round(*tasks, 0.0);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!outs) {
    std::cerr << "error: " << outs.error().message() << "\n";
    return 1;
  }
  if (outs->size() > 1) {
    std::cout << outs->size() << " tasks in one joint round to " << market.live_robots().size() << " robot(s); "
              << outs->front().messages << " messages, " << ms << " ms\n";
  }
  bool all = true;
  for (std::size_t k = 0; k < outs->size(); ++k) {
    const AuctionOutcome& out = (*outs)[k];
    const TaskSpec& task = (*tasks)[k];
    std::cout << "task " << task.id << " (" << task.kind << ")";
    if (outs->size() == 1) {
      std::cout << " announced to " << market.live_robots().size() << " robot(s); " << out.bids.size() << " bid(s), "
                << out.messages << " messages, " << ms << " ms";
    } else {
      std::cout << ": " << out.bids.size() << " bid(s)";
    }
    std::cout << "\n";
    for (const auto& b : out.bids) {
      std::cout << "  bid " << b.bidder << "/" << b.instance << " cost " << b.cost << (b.held ? "" : " (alternative)")
                << "\n";
    }
    for (const auto& r : out.refusals) std::cout << "  no bid: " << r << "\n";
    if (!out.winner) {
      std::cout << (outs->size() == 1 ? "" : "task " + task.id + ": ") << "not allocated\n";
      all = false;
      continue;
    }
    std::cout << (outs->size() == 1 ? "" : "task " + task.id + ": ") << "won by " << out.winner->bidder << "/"
              << out.winner->instance << ", coalition";
    for (const auto& m : out.winner->coalition) std::cout << " " << m;
    std::cout << "\n";
  }
  return all ? 0 : 3;
}

int echo(const DomainOptions& domain, const EchoOptions& options) {
  auto q = parse_query(options.query);
  if (!q) {
    std::cerr << "error: " << q.error().message() << "\n";
    return 1;
  }
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  auto plane = open_plane(domain, types, "comutar-echo");
  if (!plane) {
    std::cerr << "error: " << plane.error().message() << "\n";
    return 1;
  }
  QueryService service(**plane, types, "echo-" + std::to_string(::getpid()));
  auto answers = service.ask(*q, domain.wait, 1);
  if (!answers) {
    std::cerr << "error: " << answers.error().message() << "\n";
    return 1;
  }
  if (answers->empty()) {
    std::cerr << "error: no producer on domain " << domain.domain << " answered within " << domain.wait << " s\n";
    return 1;
  }
  const QueryAnswerMessage& a = answers->front();
  std::cout << "connected to " << a.producer << "/" << a.instance << " on " << a.topic << "\n" << std::flush;
  std::atomic<std::size_t> received{0};
  std::atomic<bool> lost{false};
  std::mutex out;
  ReaderEvents events;
  events.on_sample = [&](const Sample& s) {
    std::lock_guard<std::mutex> lock(out);
    if (options.count > 0 && received >= options.count) return;
    print_sample(s);
    ++received;
  };
  events.on_deadline_missed = [&] {
    std::lock_guard<std::mutex> lock(out);
    std::cout << "deadline missed: the producer is silent\n" << std::flush;
  };
  events.on_liveliness = [&](int alive) {
    if (alive == 0) lost = true;
  };
  auto connection = service.connect(*q, a, events);
  if (!connection) {
    std::cerr << "error: " << connection.error().message() << "\n";
    return 1;
  }
  // Until the count is reached, the query's duration ends, or the producer goes away.
  const double max_wait = q->instantaneous() ? domain.wait + 5.0 : q->duration + domain.wait;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_wait);
  while (std::chrono::steady_clock::now() < end) {
    if (options.count > 0 && received >= options.count) break;
    service.tick();
    if (!(*connection)->open() || lost) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  (*connection)->close();
  std::cout << received << " sample(s)" << (lost ? ", producer lost" : "") << "\n";
  return received > 0 ? 0 : 1;
}

namespace {

// Runs one scenario and prints its summary; the task progress series for a comparison.
Result<std::vector<std::pair<double, double>>> simulate_one(const CommonOptions& common, const DomainOptions& domain,
                                                            const SimOptions& options,
                                                            const std::filesystem::path& scenario,
                                                            const std::filesystem::path& out) {
  if (options.processes) {
    auto sc = load_scenario_manifest(scenario);
    if (!sc.ok()) return Error(ErrorCode::kInvalidArgument, sc.error_text());
    if (sc.value->allocation != "auction") {
      return Error(ErrorCode::kInvalidArgument,
                   scenario.string() + ": --processes runs scenarios whose tasks are auctioned (\"allocation\": "
                                       "\"auction\"); a scripted scenario runs embedded only");
    }
    simhost::SimServerOptions so;
    so.scenario = scenario;
    so.speed = options.speed;
    so.seed = options.seed;
    so.out = out;
    so.images = !options.no_images;
    so.spawn_robots = true;
    so.self = std::filesystem::read_symlink("/proc/self/exe");
    so.plugin_paths = common.plugin_paths;
    const simhost::SimServerResult r = simhost::run_sim_server(domain.domain, domain.wait, so);
    if (r.code != 0) return Error(ErrorCode::kInternal, scenario.string() + ": the distributed run failed");
    std::cout << std::fixed << std::setprecision(1) << r.duration << " s simulated in " << r.wall_seconds
              << " s, one process per robot (" << std::setprecision(2) << r.duration / std::max(r.wall_seconds, 1e-9)
              << "x real time)\n";
    return r.task_progress;
  }
  simhost::SimRunOptions o{scenario, out, options.seed, !options.no_images};
  auto run = simhost::SimRun::create(o, common.plugin_paths, shipped_plugin_dir(common));
  if (!run) return run.error();
  auto summary = (*run)->run();
  if (!summary) return summary.error();
  for (const auto& line : summary->lines) std::cout << line << "\n";
  std::cout << std::fixed << std::setprecision(1) << summary->duration << " s simulated in " << summary->wall_seconds
            << " s (" << std::setprecision(0) << summary->duration / std::max(summary->wall_seconds, 1e-9)
            << "x real time)\n";
  return summary->task_progress;
}

}  // namespace

int simulate(const CommonOptions& common, const DomainOptions& domain, const SimOptions& options) {
  namespace fs = std::filesystem;
  if (options.scenarios.size() == 1) {
    auto r = simulate_one(common, domain, options, options.scenarios.front(), options.out);
    if (!r) {
      std::cerr << "error: " << r.error().message() << "\n";
      return 1;
    }
    return 0;
  }
  // Several runs side by side (Fig. 9): each into its own folder, then one figure.
  std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> series;
  for (const fs::path& scenario : options.scenarios) {
    const std::string name = scenario.stem().string();
    std::cout << "== " << name << "\n";
    auto r = simulate_one(common, domain, options, scenario, options.out.empty() ? fs::path() : options.out / name);
    if (!r) {
      std::cerr << "error: " << r.error().message() << "\n";
      return 1;
    }
    series.emplace_back(name, std::move(*r));
  }
  if (options.out.empty()) return 0;
  std::ofstream csv(options.out / "comparison.csv");
  csv << "run,t,mean_task_progress\n";
  for (const auto& [name, points] : series) {
    std::ofstream one(options.out / ("comparison_" + name + ".csv"));
    for (const auto& [t, p] : points) {
      csv << name << "," << t << "," << p << "\n";
      one << t << "," << p << "\n";
    }
  }
  std::cout << "wrote " << (options.out / "comparison.csv").string() << "\n";
  if (options.no_images) return 0;
  const fs::path script = options.out / "comparison.gp";
  {
    std::ofstream gp(script);
    gp << "set datafile separator ','\nset terminal pngcairo size 900,600 noenhanced\n";
    gp << "set output '" << (options.out / "comparison.png").string() << "'\n";
    gp << "set title 'Mean task progress per run'\nset xlabel 't (s)'\nset ylabel 'progress'\nset yrange [0:1.05]\n";
    gp << "set key bottom right\nplot ";
    for (std::size_t i = 0; i < series.size(); ++i) {
      gp << (i ? ", " : "") << "'" << (options.out / ("comparison_" + series[i].first + ".csv")).string()
         << "' using 1:2 with lines lw 2 title '" << series[i].first << "'";
    }
    gp << "\n";
  }
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "error: gnuplot failed (install gnuplot-nox, or pass --no-images)\n";
    return 1;
  }
  std::cout << "wrote " << (options.out / "comparison.png").string() << "\n";
  return 0;
}

int sim_server(const DomainOptions& domain, const SimServerOptions& options) {
  return simhost::run_sim_server(domain.domain, domain.wait, options).code;
}

}  // namespace comutar::cli
