// The task service (docs/dispatcher.md), each figure against a baseline measured in the same run:
//   - stored transitions per second, synchronous=FULL (TaskStore::write, one transaction and one
//     fsync each) against the same rows written with raw SQLite calls, one transaction each;
//   - submit -> stored acknowledgement p50/p99 (TaskClient -> Dispatcher over DDS, two
//     participants in this process, a real store file) against a bare request/reply echo on
//     the same topics (what DDS alone costs);
//   - submit -> award p50 with N robots (RobotNodes with four quick_task actions each, one DDS
//     participant per robot) against Auctioneer::run of the same task on a DdsMarket;
//   - failover over --failovers runs: an active dispatcher stops (its beats end, as a killed
//     one's do) and the time until the standby's first award of a task submitted right after,
//     against the lease (the floor of any failover).
// The store file goes in --dir (default: the current folder): /tmp may be a tmpfs, where fsync
// costs nothing.
// Usage: dispatcher_bench [--tasks N] [--robots N] [--failovers N] [--domain D] [--dir PATH]
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include <spdlog/spdlog.h>

#include "dispatch/dispatcher.hpp"
#include "dispatch/task_client.hpp"
#include "distributed/robot_node.hpp"
#include "model/sync.hpp"
#include "plugin/plugin_loader.hpp"

namespace {

using namespace comutar;
namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;

double ms_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

struct Args {
  std::size_t tasks = 300;
  std::size_t robots = 10;
  std::size_t failovers = 20;
  int domain = 232;
  fs::path dir = ".";
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--tasks")) a.tasks = std::stoul(argv[i + 1]);
    if (!std::strcmp(argv[i], "--robots")) a.robots = std::stoul(argv[i + 1]);
    if (!std::strcmp(argv[i], "--failovers")) a.failovers = std::stoul(argv[i + 1]);
    if (!std::strcmp(argv[i], "--domain")) a.domain = std::stoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--dir")) a.dir = argv[i + 1];
  }
  return a;
}

fs::path fresh(const Args& a, const std::string& name) {
  const fs::path p = a.dir / ("comutar_bench_" + std::to_string(::getpid()) + "_" + name + ".db");
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(p.string() + suffix);
  return p;
}

// Stored transitions per second: the store against raw SQLite doing the same work.
void bench_store(const Args& a) {
  const std::size_t n = a.tasks * 4;
  const fs::path ours = fresh(a, "store");
  auto store = TaskStore::open(ours);
  if (!store) std::exit((std::fprintf(stderr, "%s\n", store.error().message().c_str()), 1));
  TaskRecord r;
  r.spec = TaskSpec{"t", "quick", Parameters({{"ticks", std::int64_t{3}}})};
  auto t0 = SteadyClock::now();
  for (std::size_t i = 0; i < n; ++i) {
    r.spec.id = "t" + std::to_string(i % a.tasks);
    (void)(*store)->write(r, TaskEvent{r.spec.id, static_cast<double>(i), "progress", "10%"});
  }
  const double ours_s = ms_since(t0) / 1000.0;
  store->reset();
  const fs::path raw = fresh(a, "raw");
  sqlite3* db = nullptr;
  sqlite3_open(raw.c_str(), &db);
  sqlite3_exec(db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL; CREATE TABLE tasks(id TEXT PRIMARY KEY, state TEXT); "
               "CREATE TABLE transitions(seq INTEGER PRIMARY KEY AUTOINCREMENT, task_id TEXT, t REAL, what TEXT)",
               nullptr, nullptr, nullptr);
  t0 = SteadyClock::now();
  for (std::size_t i = 0; i < n; ++i) {
    const std::string id = "t" + std::to_string(i % a.tasks);
    const std::string sql = "BEGIN; INSERT INTO tasks VALUES('" + id + "', 'running') ON CONFLICT(id) DO UPDATE SET state = 'running'; "
                            "INSERT INTO transitions(task_id, t, what) VALUES('" + id + "', " + std::to_string(i) + ", 'progress'); COMMIT";
    sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  }
  const double raw_s = ms_since(t0) / 1000.0;
  sqlite3_close(db);
  std::printf("stored transitions (synchronous=FULL, one commit each, %zu): comutar %.0f/s, raw SQLite %.0f/s, ratio %.2f\n", n,
              static_cast<double>(n) / ours_s, static_cast<double>(n) / raw_s, raw_s / ours_s);
  for (const fs::path& p : {ours, raw}) {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(p.string() + suffix);
  }
}

std::unique_ptr<TaskStore> open_store(const fs::path& file) {
  auto s = TaskStore::open(file);
  if (!s) std::exit((std::fprintf(stderr, "%s\n", s.error().message().c_str()), 1));
  return std::move(*s);
}

std::unique_ptr<DataPlane> plane(const Args& a, const InformationTypeRegistry& types, const std::string& name) {
  DataPlaneOptions o;
  o.domain_id = a.domain;
  o.participant_name = name;
  auto p = DataPlane::create(o, types);
  if (!p) std::exit((std::fprintf(stderr, "%s\n", p.error().message().c_str()), 1));
  return std::move(*p);
}

// The bare request/reply round trip on the service's topics: a responder answers at once.
std::vector<double> echo_round_trips(const Args& a, const InformationTypeRegistry& types) {
  auto server = plane(a, types, "echo_server");
  auto client_plane = plane(a, types, "echo_client");
  TaskTopics* st = *server->tasks();
  st->on_request([st](const TaskRequestMessage& m) {
    TaskReplyMessage r;
    r.recipient = m.requester;
    r.request_id = m.request_id;
    r.accepted = true;
    (void)st->send_reply(r);
  });
  auto client = TaskClient::create(*client_plane, "bench");
  std::vector<double> out;
  for (std::size_t i = 0; i < a.tasks; ++i) {
    TaskRequestMessage m;
    m.kind = "quick";
    const auto t0 = SteadyClock::now();
    if (client->request(m, 5.0).ok() && i > 0) out.push_back(ms_since(t0));  // the first one waits for discovery
  }
  st->on_request({});
  return out;
}

std::vector<double> ack_round_trips(const Args& a, const InformationTypeRegistry& types) {
  auto server = plane(a, types, "bench_dispatcher");
  auto client_plane = plane(a, types, "bench_client");
  const fs::path file = fresh(a, "ack");
  auto dispatcher = Dispatcher::open(*server, open_store(file), DispatcherOptions{});
  if (!dispatcher) std::exit((std::fprintf(stderr, "%s\n", dispatcher.error().message().c_str()), 1));
  std::atomic<bool> stop{false};
  std::thread run([&] { (void)(*dispatcher)->run(stop); });
  auto client = TaskClient::create(*client_plane, "bench");
  std::vector<double> out;
  for (std::size_t i = 0; i < a.tasks; ++i) {
    TaskRequestMessage m;
    m.kind = "quick";
    m.params_json = R"({"ticks": 3})";
    const auto t0 = SteadyClock::now();
    auto r = client->request(m, 5.0);
    if (r.ok() && r->accepted && i > 0) out.push_back(ms_since(t0));
  }
  stop = true;
  run.join();
  dispatcher->reset();
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(file.string() + suffix);
  return out;
}

void bench_ack(const Args& a, const InformationTypeRegistry& types) {
  const auto echo = echo_round_trips(a, types);
  const auto ack = ack_round_trips(a, types);
  std::printf("submit -> stored acknowledgement (%zu, over DDS): p50 %.2f ms, p99 %.2f ms; bare DDS request/reply p50 %.2f ms, "
              "p99 %.2f ms; ratio p50 %.2f\n",
              ack.size(), percentile(ack, 0.5), percentile(ack, 0.99), percentile(echo, 0.5), percentile(echo, 0.99),
              percentile(ack, 0.5) / std::max(1e-9, percentile(echo, 0.5)));
}

const char* kQuickRobot = R"({"id": "%s", "resources": {"bandwidth": {"capacity": 100}}, "plugins": ["test_demands"],
  "actions": [{"name": "a", "action": "quick_task"}, {"name": "b", "action": "quick_task"},
              {"name": "c", "action": "quick_task"}, {"name": "d", "action": "quick_task"}]})";

// N robots stepping on threads of their own; the dispatcher's tasks are awarded to them.
struct Fleet {
  Catalog catalog;
  PluginLoader loader{catalog};
  std::vector<std::unique_ptr<RobotNode>> nodes;
  std::atomic<bool> stop{false};
  std::thread stepper;
  Fleet(const Args& a) {
    if (!loader.load(std::string(COMUTAR_TEST_PLUGIN_DIR) + "/libtest_demands.so").ok()) std::exit(1);
    for (std::size_t i = 0; i < a.robots; ++i) {
      char json[512];
      std::snprintf(json, sizeof json, kQuickRobot, ("q" + std::to_string(i)).c_str());
      RobotNodeOptions o;
      o.dds.domain_id = a.domain;
      auto node = RobotNode::create(*parse_robot_manifest(json).value, catalog, Devices{}, o, {});
      if (!node) std::exit((std::fprintf(stderr, "%s\n", node.error().message().c_str()), 1));
      nodes.push_back(std::move(*node));
    }
    stepper = std::thread([this] {
      const auto t0 = SteadyClock::now();
      while (!stop) {
        const double t = ms_since(t0) / 1000.0;
        for (auto& n : nodes) n->step(t);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
  ~Fleet() {
    stop = true;
    stepper.join();
  }
};

void bench_award(const Args& a, const InformationTypeRegistry& types) {
  Fleet fleet(a);
  auto server = plane(a, types, "bench_dispatcher");
  auto client_plane = plane(a, types, "bench_client");
  const fs::path file = fresh(a, "award");
  auto dispatcher = Dispatcher::open(*server, open_store(file), DispatcherOptions{});
  std::atomic<bool> stop{false};
  std::thread run([&] { (void)(*dispatcher)->run(stop); });
  auto client = TaskClient::create(*client_plane, "bench");
  while (server->robots().size() < a.robots) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::vector<double> award;
  const std::size_t n = std::min<std::size_t>(a.tasks, 50);
  for (std::size_t i = 0; i < n; ++i) {
    TaskRequestMessage m;
    m.kind = "quick";
    m.task_id = "award" + std::to_string(i);
    const auto t0 = SteadyClock::now();
    if (!client->request(m, 5.0).ok()) continue;
    while (ms_since(t0) < 5000) {
      auto s = (*dispatcher)->status(m.task_id);
      if (s && (s->state == "running" || s->state == "completed")) {
        award.push_back(ms_since(t0));
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  stop = true;
  run.join();
  // The baseline: the same auction run directly on a market of its own.
  DdsMarket market(*client_plane, "bench_auctioneer", nullptr, nullptr, {});
  Auctioneer auctioneer(market);
  std::vector<double> direct;
  for (std::size_t i = 0; i < n; ++i) {
    const auto t0 = SteadyClock::now();
    auto out = auctioneer.run(TaskSpec{"direct" + std::to_string(i), "quick", Parameters{}}, 0.0);
    if (out.ok() && out->winner) {
      direct.push_back(ms_since(t0));
    } else if (i == 0) {
      std::fprintf(stderr, "baseline auction: %s\n", out.ok() ? (out->refusals.empty() ? "no bid" : out->refusals[0].c_str())
                                                              : out.error().message().c_str());
    }
    auctioneer.release("direct" + std::to_string(i), 0.0);
  }
  dispatcher->reset();
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(file.string() + suffix);
  std::printf("submit -> award with %zu robots (%zu tasks, one at a time): p50 %.1f ms, p99 %.1f ms; Auctioneer::run alone p50 "
              "%.1f ms; ratio p50 %.2f\n",
              a.robots, award.size(), percentile(award, 0.5), percentile(award, 0.99), percentile(direct, 0.5),
              percentile(award, 0.5) / std::max(1e-9, percentile(direct, 0.5)));
}

// One dispatcher with its own participant and store, running on a thread of its own.
struct Running {
  std::unique_ptr<DataPlane> plane;
  std::unique_ptr<Dispatcher> dispatcher;
  std::atomic<bool> stop{false};
  std::thread thread;
  fs::path file;
  Running(const Args& a, const InformationTypeRegistry& types, const std::string& id) {
    plane = ::plane(a, types, id);
    file = fresh(a, id);
    DispatcherOptions o;
    o.id = id;
    auto d = Dispatcher::open(*plane, open_store(file), o);
    if (!d) std::exit((std::fprintf(stderr, "%s\n", d.error().message().c_str()), 1));
    dispatcher = std::move(*d);
    if (std::getenv("COMUTAR_BENCH_VERBOSE") != nullptr) {
      dispatcher->on_log([id](const std::string& line) { std::fprintf(stderr, "[%s] %s\n", id.c_str(), line.c_str()); });
    }
    thread = std::thread([this] { (void)dispatcher->run(stop); });
  }
  ~Running() {
    stop = true;
    thread.join();
    dispatcher.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(file.string() + suffix);
  }
};

void bench_failover(const Args& a, const InformationTypeRegistry& types) {
  Args small = a;
  small.robots = 2;
  Fleet fleet(small);
  auto client_plane = plane(a, types, "bench_client");
  auto client = TaskClient::create(*client_plane, "bench");
  std::vector<double> takeover, award;
  for (std::size_t run = 0; run < a.failovers; ++run) {
    auto active = std::make_unique<Running>(a, types, "a" + std::to_string(run));
    const auto started = SteadyClock::now();
    while (!active->dispatcher->active() && ms_since(started) < 10000) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!active->dispatcher->active()) {
      std::fprintf(stderr, "failover run %zu: the first dispatcher never became active\n", run);
      continue;
    }
    Running standby(a, types, "b" + std::to_string(run));
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // it hears the active one and the robots
    const auto t0 = SteadyClock::now();
    active.reset();
    TaskRequestMessage m;
    m.kind = "quick";
    m.task_id = "after" + std::to_string(run);
    while (!standby.dispatcher->active() && ms_since(t0) < 10000) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    takeover.push_back(ms_since(t0));
    if (!client->request(m, 5.0).ok()) continue;
    while (ms_since(t0) < 15000) {
      auto s = standby.dispatcher->status(m.task_id);
      if (s && s->allocations > 0) {
        award.push_back(ms_since(t0));
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    TaskRequestMessage cancel;  // the robots let go before the next run
    cancel.op = TaskOp::kCancel;
    cancel.task_id = m.task_id;
    (void)client->request(cancel, 5.0);
  }
  std::printf("failover (%zu runs, lease %.1f s): standby active p50 %.0f ms, p99 %.0f ms; first award p50 %.0f ms, p99 %.0f ms; "
              "ratio to the lease p99 %.2f\n",
              award.size(), DispatcherOptions{}.lease, percentile(takeover, 0.5), percentile(takeover, 0.99),
              percentile(award, 0.5), percentile(award, 0.99), percentile(award, 0.99) / (1000 * DispatcherOptions{}.lease));
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::err);
  const Args a = parse(argc, argv);
  const auto types = InformationTypeRegistry::with_builtins();
  bench_store(a);
  bench_ack(a, types);
  bench_award(a, types);
  bench_failover(a, types);
  return 0;
}
