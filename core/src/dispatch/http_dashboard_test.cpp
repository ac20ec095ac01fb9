// The HTTP API and the dashboard's streams on a real dispatcher (a DDS participant, a SQLite
// store) with a real robot on the domain, through real HTTP clients: the token, malformed
// requests, the fleet snapshot, fifty event streams at once and clients that go away.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "dispatch/dashboard.hpp"
#include "dispatch/fleet_view.hpp"
#include "dispatch/http_api.hpp"
#include "distributed/robot_node.hpp"
#include "plugin/plugin_loader.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using json = nlohmann::json;
using namespace std::chrono_literals;

class HttpDashboard : public ::testing::Test {
 protected:
  void SetUp() override {
    domain = test::unique_domain(70, 75);  // no other test uses them
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_demands")).ok());
    DataPlaneOptions o;
    o.domain_id = domain;
    o.participant_name = "dispatcher";
    auto p = DataPlane::create(o, catalog.types());
    ASSERT_TRUE(p.ok()) << p.error().message();
    plane = std::move(*p);
    file = std::filesystem::temp_directory_path() / ("comutar_http_" + std::to_string(::getpid()) + "_" + std::to_string(domain) + ".db");
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
    auto store = TaskStore::open(file);
    ASSERT_TRUE(store.ok()) << store.error().message();
    auto d = Dispatcher::open(*plane, std::move(*store), DispatcherOptions{});
    ASSERT_TRUE(d.ok()) << d.error().message();
    dispatcher = std::move(*d);
    runner = std::thread([this] { (void)dispatcher->run(stop); });
  }
  void TearDown() override {
    api.reset();
    dashboard.reset();
    fleet.reset();
    stop = true;
    if (runner.joinable()) runner.join();
    dispatcher.reset();
    node.reset();
    plane.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  }
  void serve(const std::string& token) {
    auto f = FleetView::start(*plane, catalog.types(), "dashboard");
    ASSERT_TRUE(f.ok()) << f.error().message();
    fleet = std::move(*f);
    dashboard = std::make_unique<Dashboard>(*dispatcher, fleet.get(), DashboardOptions{default_web_dir(), std::nullopt, 0.2});
    HttpOptions h;
    h.token = token;
    h.dashboard = dashboard.get();
    auto a = HttpApi::start(*dispatcher, h);
    ASSERT_TRUE(a.ok()) << a.error().message();
    api = std::move(*a);
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", api->port());
    c.set_read_timeout(10, 0);
    return c;
  }
  static std::string task_body() { return R"({"id": "t1", "kind": "priced", "params": {}})"; }

  int domain = 0;
  Catalog catalog;
  PluginLoader loader{catalog};
  std::unique_ptr<DataPlane> plane;
  std::filesystem::path file;
  std::unique_ptr<Dispatcher> dispatcher;
  std::atomic<bool> stop{false};
  std::thread runner;
  std::unique_ptr<RobotNode> node;
  std::unique_ptr<FleetView> fleet;
  std::unique_ptr<Dashboard> dashboard;
  std::unique_ptr<HttpApi> api;
};

TEST_F(HttpDashboard, WithoutATokenNothingIsSubmittedOrCancelledAndWithTheWrongOneNeither) {
  serve("");
  auto c = client();
  auto r = c.Post("/api/tasks", task_body(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_NE(r->body.find("--http-token"), std::string::npos) << r->body;
  auto d = c.Delete("/api/tasks/t1");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->status, 403);
  EXPECT_TRUE(dispatcher->table().empty()) << "nothing stored";
  auto list = c.Get("/api/tasks");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200) << "reading stays open";
}

TEST_F(HttpDashboard, TheTokenGivenIsTheOneThatSubmits) {
  serve("s3cret");
  auto c = client();
  auto none = c.Post("/api/tasks", task_body(), "application/json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer");
  auto wrong = c.Post("/api/tasks", {{"Authorization", "Bearer guess"}}, task_body(), "application/json");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_TRUE(dispatcher->table().empty()) << "nothing stored";
  ASSERT_TRUE(test::wait_until([&] { return dispatcher->active(); }, 5s));
  auto right = c.Post("/api/tasks", {{"Authorization", "Bearer s3cret"}}, task_body(), "application/json");
  ASSERT_TRUE(right);
  EXPECT_EQ(right->status, 201) << right->body;
  ASSERT_TRUE(test::wait_until([&] { return dispatcher->status("t1").has_value(); }, 5s));
}

TEST_F(HttpDashboard, MalformedRequestsAreClearErrorsAndStoreNothing) {
  serve("s3cret");
  auto c = client();
  const httplib::Headers auth{{"Authorization", "Bearer s3cret"}};
  auto bad_json = c.Post("/api/tasks", auth, "{\"kind\": ", "application/json");
  ASSERT_TRUE(bad_json);
  EXPECT_EQ(bad_json->status, 400);
  EXPECT_TRUE(json::parse(bad_json->body).contains("error"));
  auto bad_field = c.Post("/api/tasks", auth, R"({"kind": 3})", "application/json");
  ASSERT_TRUE(bad_field);
  EXPECT_EQ(bad_field->status, 400);
  EXPECT_NE(bad_field->body.find("kind"), std::string::npos) << bad_field->body;
  auto huge = c.Post("/api/tasks", auth, std::string(2 << 20, 'x'), "application/json");
  ASSERT_TRUE(huge);
  EXPECT_EQ(huge->status, 413);
  auto nowhere = c.Get("/api/nothing");
  ASSERT_TRUE(nowhere);
  EXPECT_EQ(nowhere->status, 404);
  EXPECT_TRUE(json::parse(nowhere->body).contains("error"));
  auto unknown = c.Delete("/api/tasks/none", auth);
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  EXPECT_TRUE(dispatcher->table().empty()) << "nothing stored";
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("dashboard.js"), std::string::npos) << "the page, from " << default_web_dir();
}

// The snapshot's robots come from the framework: the robot's presence, then its state topic.
TEST_F(HttpDashboard, TheFleetSnapshotShowsARobotsActionsAndResourceLoads) {
  RobotNodeOptions o;
  o.dds.domain_id = domain;
  const std::string manifest = R"({"id": "r1", "resources": {"bandwidth": {"capacity": 100}}, "actions": [)"
                               R"({"name": "p0", "action": "priced_task", "params": {"cost": 1, "mbps": 30}},)"
                               R"({"name": "p1", "action": "priced_task", "params": {"cost": 2, "mbps": 10}}]})";
  auto n = RobotNode::create(test::robot_manifest(manifest), catalog, Devices{}, o, {});
  ASSERT_TRUE(n.ok()) << n.error().message();
  node = std::move(*n);
  ASSERT_TRUE(node->activate("p0", 0.0).ok());
  serve("s3cret");
  auto c = client();
  json r1, last;
  ASSERT_TRUE(test::wait_until(
      [&] {
        node->step(0.5);
        auto res = c.Get("/api/fleet");
        if (!res || res->status != 200) return false;
        last = json::parse(res->body);
        for (const json& r : last["robots"]) {
          if (r["id"] == "r1" && !r["window"].is_null()) r1 = r;
        }
        return !r1.is_null();
      },
      10s))
      << "r1 and its state: " << last.dump();
  EXPECT_TRUE(r1["present"].get<bool>());
  ASSERT_EQ(r1["actions"].size(), 2u);
  EXPECT_EQ(r1["actions"][0]["instance"], "p0");
  EXPECT_EQ(r1["actions"][0]["state"], "active");
  EXPECT_EQ(r1["actions"][1]["state"], "idle");
  ASSERT_EQ(r1["resources"].size(), 1u);
  EXPECT_EQ(r1["resources"][0]["name"], "bandwidth");
  EXPECT_DOUBLE_EQ(r1["resources"][0]["capacity"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(r1["resources"][0]["amount"].get<double>(), 30.0) << r1.dump();
  ASSERT_EQ(r1["resources"][0]["holds"].size(), 1u);
  EXPECT_EQ(r1["resources"][0]["holds"][0]["holder"], "r1/p0");
  EXPECT_FALSE(r1["resources"][0]["holds"][0]["teammate"].get<bool>());
  // A task's round: its bid, its winner and the coalition, in the snapshot's auction panel.
  ASSERT_TRUE(test::wait_until([&] { return dispatcher->active(); }, 5s));
  auto posted = c.Post("/api/tasks", {{"Authorization", "Bearer s3cret"}}, R"({"id": "t2", "kind": "priced"})", "application/json");
  ASSERT_TRUE(posted);
  ASSERT_EQ(posted->status, 201) << posted->body;
  json round;
  ASSERT_TRUE(test::wait_until(
      [&] {
        auto res = c.Get("/api/fleet");
        if (!res) return false;
        last = json::parse(res->body);
        for (const json& a : last["auctions"]) {
          if (a["task"] == "t2") round = a;
        }
        return !round.is_null();
      },
      10s))
      << last.dump();
  ASSERT_TRUE(round["winner"].is_object()) << round.dump();
  EXPECT_EQ(round["winner"]["bidder"], "r1");
  EXPECT_EQ(round["bids"].size(), 1u);
  EXPECT_EQ(round["winner"]["coalition"], json::array({"r1/p1"})) << "the idle instance bid";
  // The robot goes: it stays, marked as left.
  node.reset();
  ASSERT_TRUE(test::wait_until(
      [&] {
        auto res = c.Get("/api/fleet");
        if (!res) return false;
        const json snapshot = json::parse(res->body);
        for (const json& r : snapshot["robots"]) {
          if (r["id"] == "r1") return !r["present"].get<bool>() && r["left_ago"].is_number();
        }
        return false;
      },
      10s));
}

// Fifty clients follow the stream at once, each at five snapshots a second; half of them go
// away mid-stream, and the server goes on serving the rest and new requests.
TEST_F(HttpDashboard, FiftyStreamsAtOnceAndClientsThatGoAway) {
  serve("");
  constexpr int kClients = 50;
  std::atomic<int> done{0}, ok{0};
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i) {
    clients.emplace_back([&, i] {
      httplib::Client c("127.0.0.1", api->port());
      c.set_read_timeout(10, 0);
      int events = 0;
      std::string buffer;
      const int wanted = i % 2 == 0 ? 10 : 3;  // the odd ones leave early
      auto res = c.Get("/api/events", [&](const char* data, std::size_t n) {
        buffer.append(data, n);
        for (std::size_t at; (at = buffer.find("\n\n")) != std::string::npos; buffer.erase(0, at + 2)) {
          const std::string event = buffer.substr(0, at);
          const auto data_at = event.find("data: ");
          if (data_at == std::string::npos) continue;
          const json s = json::parse(event.substr(data_at + 6), nullptr, false);
          if (!s.is_discarded() && s.contains("robots") && s.contains("tasks")) ++events;
        }
        return events < wanted;  // false: this client hangs up
      });
      if (events >= wanted) ++ok;
      ++done;
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(ok.load(), kClients) << "every client got its snapshots";
  EXPECT_TRUE(test::wait_until([&] { return dashboard->streams() == 0; }, 5s)) << dashboard->streams() << " streams left open";
  auto c = client();
  auto after = c.Get("/api/tasks");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200);
}

TEST_F(HttpDashboard, AStreamSendsFiveSnapshotsASecondWithRisingIds) {
  serve("");
  httplib::Client c("127.0.0.1", api->port());
  std::vector<long> ids;
  std::string buffer;
  const auto start = std::chrono::steady_clock::now();
  c.Get("/api/events", [&](const char* data, std::size_t n) {
    buffer.append(data, n);
    for (std::size_t at; (at = buffer.find("\n\n")) != std::string::npos; buffer.erase(0, at + 2)) {
      if (buffer.rfind("id: ", 0) == 0) ids.push_back(std::stol(buffer.substr(4)));
    }
    return std::chrono::steady_clock::now() - start < 3s;
  });
  ASSERT_GE(ids.size(), 10u) << "at 0.2 s a snapshot, 3 s bring about 15";
  for (std::size_t i = 1; i < ids.size(); ++i) EXPECT_GT(ids[i], ids[i - 1]);
}

}  // namespace
}  // namespace comutar
