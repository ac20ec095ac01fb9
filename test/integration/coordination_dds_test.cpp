// Coordination across processes (paper §III-D, Fig. 5) over DDS: real robot nodes, each with its
// own participant. A relay's demands on its gateway's bandwidth and position travel to the
// gateway, which admits them into its own ledger (Eq. 5 there, with its own demands) and keeps
// them only while they are renewed; a gateway that leaves or drops them fails the relay; forged
// or malformed demands are refused; and the auction allocates a relay through a gateway.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "allocation/auction.hpp"
#include "distributed/dds_market.hpp"
#include "distributed/robot_node.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using namespace std::chrono_literals;

constexpr const char* kGateway = R"({"id": "gw", "resources": {"bandwidth": {"capacity": 50}, "position": {}},
  "actions": [{"name": "own", "action": "bandwidth_demand", "params": {"mbps": 20}},
              {"name": "stay", "action": "region_demand", "params": {"x0": 10, "x1": 12}}]})";

constexpr const char* kSource = R"({"id": "src", "resources": {"bandwidth": {"capacity": 100}},
  "actions": [{"name": "relay", "action": "remote_bandwidth_demand", "params": {"gateway": "gw", "mbps": 25}},
              {"name": "big", "action": "remote_bandwidth_demand", "params": {"gateway": "gw", "mbps": 10}},
              {"name": "lost", "action": "remote_bandwidth_demand", "params": {"gateway": "nobody", "mbps": 1}}]})";

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class CoordinationDdsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain = test::unique_domain(188, 193);  // auction_dds_tests use 160 to 187
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_demands")).ok());
    ASSERT_TRUE(loader.load(test::plugin_file("comutar_relay_data")).ok());
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_custom_kind")).ok());
  }
  void TearDown() override {
    auctioneers.clear();
    markets.clear();
    nodes.clear();
  }
  RobotNode& node(const std::string& json) {
    RobotNodeOptions o;
    o.dds.domain_id = domain;
    o.dds.liveliness_lease = 1.0;
    o.demands = demand_options;
    o.market.bid_window = 3.0;
    auto n = RobotNode::create(test::robot_manifest(json), catalog, Devices{}, o, wall_now);
    EXPECT_TRUE(n.ok()) << (n.ok() ? "" : n.error().message());
    nodes.push_back(std::move(*n));
    return *nodes.back();
  }
  // Every node sees the `n - 1` others on the presence topic.
  void wait_for_peers(std::size_t n) {
    for (auto& node : nodes) {
      const std::string self = node->robot().id();
      ASSERT_TRUE(test::wait_until([&] {
        const auto robots = node->plane().robots();
        return std::count_if(robots.begin(), robots.end(), [&](const RobotPresence& r) { return r.robot_id != self; }) + 1 >=
               static_cast<long>(n);
      }, 10s)) << self;
    }
  }
  static std::vector<std::string> holders(RobotNode& n) {
    MutexLock lock(n.mutex());
    return n.robot().ledger().holders();
  }
  static bool holds(RobotNode& n, const std::string& holder) {
    auto h = holders(n);
    return std::find(h.begin(), h.end(), holder) != h.end();
  }
  static ActionState state(RobotNode& n, const std::string& inst) {
    MutexLock lock(n.mutex());
    return *n.robot().state(inst);
  }
  static Admission can_admit(RobotNode& n, const std::string& inst) {
    MutexLock lock(n.mutex());
    return n.robot().can_admit(inst, wall_now());
  }
  // Steps the nodes for `seconds` of wall time at 20 Hz.
  static void run(const std::vector<RobotNode*>& stepping, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      for (RobotNode* n : stepping) n->step(wall_now());
      std::this_thread::sleep_for(50ms);
    }
  }

  int domain = 0;
  Catalog catalog;
  PluginLoader loader{catalog};
  DemandExchangeOptions demand_options{.reply_timeout = 2.0, .lease = 1.5, .refresh = 0.2};
  std::vector<std::unique_ptr<RobotNode>> nodes;
  std::vector<std::unique_ptr<DdsMarket>> markets;
  std::vector<std::unique_ptr<Auctioneer>> auctioneers;
};

TEST_F(CoordinationDdsTest, TheGatewayAdmitsARelaysDemandsIntoItsOwnLedger) {
  RobotNode& gw = node(kGateway);
  RobotNode& src = node(kSource);
  wait_for_peers(2);
  ASSERT_TRUE(gw.activate("own", wall_now()).ok());
  Status relay = src.activate("relay", wall_now());
  ASSERT_TRUE(relay.ok()) << relay.message();
  // The relay's demands live in the gateway's ledger, in the gateway's process.
  EXPECT_TRUE(holds(gw, "src/relay"));
  EXPECT_EQ(gw.demands().guests(), std::vector<std::string>{"src/relay"});
  EXPECT_FALSE(holds(src, "src/relay")) << "the relay reserves nothing on its own robot";
  // 20 + 25 + 10 > 50 on gw's link: refused by gw although src's own link is idle.
  Admission big = can_admit(src, "big");
  ASSERT_FALSE(big.admitted());
  EXPECT_NE(big.refusals[0].find("bandwidth@gw"), std::string::npos) << big.refusals[0];
  // The gateway itself can no longer go where the relay does not allow (x in [-1, 1]).
  Admission stay = can_admit(gw, "stay");
  ASSERT_FALSE(stay.admitted());
  EXPECT_NE(stay.refusals[0].find("position@gw"), std::string::npos) << stay.refusals[0];
  Admission lost = can_admit(src, "lost");
  ASSERT_FALSE(lost.admitted());
  EXPECT_NE(lost.refusals[0].find("unknown robot 'nobody'"), std::string::npos) << lost.refusals[0];
  // Renewed while both run, the demands stay; released, they go.
  run({&gw, &src}, 2.5 * demand_options.lease);
  EXPECT_TRUE(holds(gw, "src/relay"));
  EXPECT_EQ(state(src, "relay"), ActionState::kActive);
  {
    MutexLock lock(src.mutex());
    ASSERT_TRUE(src.robot().release("relay", wall_now()).ok());
  }
  EXPECT_TRUE(test::wait_until([&] { return !holds(gw, "src/relay"); }, 5s));
  EXPECT_EQ(holders(gw), std::vector<std::string>{"gw/own"});
  EXPECT_TRUE(can_admit(gw, "stay").admitted());
}

TEST_F(CoordinationDdsTest, DemandsThatAreNotRenewedExpireAndTheRelayFails) {
  RobotNode& gw = node(kGateway);
  RobotNode& src = node(kSource);
  wait_for_peers(2);
  ASSERT_TRUE(src.activate("relay", wall_now()).ok());
  ASSERT_TRUE(holds(gw, "src/relay"));
  // src's control loop hangs: it renews nothing while the gateway runs on.
  run({&gw}, 2.0 * demand_options.lease);
  EXPECT_FALSE(holds(gw, "src/relay")) << "the lease ran out";
  EXPECT_EQ(gw.demands().stats().revoked, 1u);
  // src hears of it on its next tick: the relay stops, and says why.
  ASSERT_TRUE(test::wait_until([&] {
    src.step(wall_now());
    return state(src, "relay") == ActionState::kFailed;
  }, 5s));
  MutexLock lock(src.mutex());
  EXPECT_NE(src.robot().last_error("relay").find("gw dropped its demands: not renewed"), std::string::npos)
      << src.robot().last_error("relay");
}

TEST_F(CoordinationDdsTest, AGatewayThatStopsFailsItsRelays) {
  RobotNode& gw = node(kGateway);
  RobotNode& src = node(kSource);
  wait_for_peers(2);
  ASSERT_TRUE(src.activate("relay", wall_now()).ok());
  nodes.front().reset();  // the gateway leaves the domain cleanly
  ASSERT_TRUE(test::wait_until([&] {
    src.step(wall_now());
    return state(src, "relay") == ActionState::kFailed;
  }, 10s));
  MutexLock lock(src.mutex());
  const std::string why = src.robot().last_error("relay");
  EXPECT_TRUE(why.find("gw is stopping") != std::string::npos || why.find("gw, which holds") != std::string::npos)
      << why;
  (void)gw;
}

TEST_F(CoordinationDdsTest, ForgedMalformedOrOutgrownDemandsAreRefusedAndReserveNothing) {
  RobotNode& gw = node(kGateway);
  DataPlaneOptions o;
  o.domain_id = domain;
  o.participant_name = "rogue";
  o.liveliness_lease = 1.0;  // a presence writer offering a longer lease than the nodes ask for is not matched
  auto rogue = DataPlane::create(o, catalog.types());
  ASSERT_TRUE(rogue.ok());
  RobotPresence presence;
  presence.robot_id = "rogue";
  ASSERT_TRUE((*rogue)->announce(presence).ok());
  std::mutex mutex;
  std::map<std::string, DemandMessage> replies;
  std::vector<DemandMessage> revokes;
  std::size_t sends = 0;  // a request re-sent (its reply was slow) is answered, and counted, again
  (*rogue)->on_demand([&](const DemandMessage& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m.kind == DemandKind::kReply) replies[m.request_id] = m;
    if (m.kind == DemandKind::kRevoke) revokes.push_back(m);
  });
  ASSERT_TRUE(test::wait_until([&] { return gw.plane().robots().size() >= 2; }, 10s));
  auto reserve = [&](const std::string& id, std::vector<DemandMessage::Value> values) -> std::optional<DemandMessage> {
    DemandMessage m;
    m.kind = DemandKind::kReserve;
    m.request_id = "rogue/" + id;
    m.sender = "rogue";
    m.owner = "gw";
    m.demands = std::move(values);
    for (int i = 0; i < 3; ++i) {  // the topic may not be matched yet
      ++sends;
      EXPECT_TRUE((*rogue)->send_demand(m).ok());
      if (test::wait_until([&] {
            std::lock_guard<std::mutex> lock(mutex);
            return replies.count(m.request_id) != 0;
          }, 2s)) {
        std::lock_guard<std::mutex> lock(mutex);
        return replies[m.request_id];
      }
    }
    return std::nullopt;
  };
  auto refusal = [&](const std::string& id, DemandMessage::Value v, const std::string& expected) {
    auto r = reserve(id, {std::move(v)});
    ASSERT_TRUE(r.has_value()) << id << ": no reply";
    EXPECT_FALSE(r->admitted) << id;
    ASSERT_FALSE(r->refusals.empty()) << id;
    EXPECT_NE(r->refusals[0].find(expected), std::string::npos) << id << ": " << r->refusals[0];
  };
  // A demand in another robot's action's name does not reach gw at all: the data plane drops it
  // (dataplane/provenance.hpp), and no reply comes.
  {
    DemandMessage forged;
    forged.kind = DemandKind::kReserve;
    forged.request_id = "rogue/forged";
    forged.sender = "rogue";
    forged.owner = "gw";
    forged.demands = {{"gw/own", "bandwidth", "bandwidth", 1.0}};
    ASSERT_TRUE((*rogue)->send_demand(forged).ok());
    std::this_thread::sleep_for(500ms);
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(replies.count("rogue/forged"), 0u);
  }
  refusal("nan", {"rogue/a", "bandwidth", "bandwidth", std::nan("")}, "bandwidth@gw");
  refusal("negative", {"rogue/a", "bandwidth", "bandwidth", -5.0}, "bandwidth@gw");
  refusal("over", {"rogue/a", "bandwidth", "bandwidth", 1e9}, "bandwidth@gw");
  refusal("unknown", {"rogue/a", "cpu", "cpu", 1.0}, "does not have");
  refusal("kind", {"rogue/a", "bandwidth", "position", Region::box(0, 1, 0, 1)}, "of kind bandwidth");
  EXPECT_TRUE(holders(gw).empty());
  EXPECT_TRUE(gw.demands().guests().empty());
  // Five refusals, one per case, or more if a slow reply made a request go out again (each copy is
  // answered); never more than were sent.
  EXPECT_GE(gw.demands().stats().refused, 5u);
  EXPECT_LE(gw.demands().stats().refused, sends);
  // A sane one is admitted; a release sent in its holder's name by someone else is ignored.
  auto ok = reserve("sane", {{"rogue/a", "bandwidth", "bandwidth", 5.0}});
  ASSERT_TRUE(ok && ok->admitted);
  EXPECT_TRUE(holds(gw, "rogue/a"));
  DemandMessage release;
  release.kind = DemandKind::kRelease;
  release.sender = "src";
  release.owner = "gw";
  release.holder = "rogue/a";
  ASSERT_TRUE((*rogue)->send_demand(release).ok());
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(holds(gw, "rogue/a"));
  // Renewed with a new value, the demand is admitted again (Eq. 5 with it in place of the old);
  // a value that no longer fits is dropped, and its holder told why.
  auto load = [&] {
    MutexLock lock(gw.mutex());
    return std::get<double>(*gw.robot().ledger().load("bandwidth", wall_now()));
  };
  EXPECT_DOUBLE_EQ(load(), 5.0);
  DemandMessage update;
  update.kind = DemandKind::kUpdate;
  update.sender = "rogue";
  update.owner = "gw";
  update.holder = "rogue/a";
  update.demands = {{"rogue/a", "bandwidth", "bandwidth", 8.0}};
  ASSERT_TRUE((*rogue)->send_demand(update).ok());
  EXPECT_TRUE(test::wait_until([&] { return load() == 8.0; }, 5s)) << load();
  update.demands = {{"rogue/a", "bandwidth", "bandwidth", 1e6}};
  ASSERT_TRUE((*rogue)->send_demand(update).ok());
  ASSERT_TRUE(test::wait_until([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return !revokes.empty();
  }, 5s));
  EXPECT_FALSE(holds(gw, "rogue/a"));
  EXPECT_DOUBLE_EQ(load(), 0.0);
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(revokes.front().holder, "rogue/a");
    EXPECT_NE(revokes.front().reason.find("bandwidth@gw"), std::string::npos) << revokes.front().reason;
  }
  (*rogue)->on_demand({});
}

TEST_F(CoordinationDdsTest, APluginDefinedValueCannotTravelAndIsRefusedWithAReason) {
  RobotNode& gw = node(R"({"id": "gw", "resources": {"radio": {"kind": "radio-channels", "capacity": 2}},
                           "actions": [{"name": "own", "action": "use_channel", "params": {"channel": 3}}]})");
  RobotNode& src = node(R"({"id": "src", "actions": [{"name": "far", "action": "use_remote_channel",
                                                      "params": {"robot": "gw", "channel": 4}}]})");
  wait_for_peers(2);
  Admission a = can_admit(src, "far");
  ASSERT_FALSE(a.admitted());
  EXPECT_NE(a.refusals[0].find("cannot travel to another robot"), std::string::npos) << a.refusals[0];
  EXPECT_FALSE(src.activate("far", wall_now()).ok());
  EXPECT_TRUE(holders(gw).empty());
}

TEST_F(CoordinationDdsTest, TheAuctionAllocatesTheRelayWhoseGatewayAdmitsIt) {
  // The cheapest relay would go through gw2, whose link is too small for it: gw2 refuses, and
  // the relay through gw wins although it costs more.
  RobotNode& gw = node(kGateway);
  node(R"({"id": "gw2", "resources": {"bandwidth": {"capacity": 10}, "position": {}},
           "actions": [{"name": "own", "action": "bandwidth_demand", "params": {"mbps": 1}}]})");
  RobotNode& near = node(R"({"id": "near", "resources": {"bandwidth": {"capacity": 100}},
    "actions": [{"name": "relay", "action": "relay_data", "params": {"gateway": "gw2", "rate_hz": 100, "sample_kbit": 200}}]})");
  RobotNode& far = node(R"({"id": "far", "resources": {"bandwidth": {"capacity": 100}},
    "actions": [{"name": "relay", "action": "relay_data", "params": {"gateway": "gw", "rate_hz": 100, "sample_kbit": 250}}]})");
  ASSERT_TRUE(gw.activate("own", wall_now()).ok());  // 20 of gw's 50 Mb/s
  DataPlaneOptions o;
  o.domain_id = domain;
  o.participant_name = "auctioneer";
  auto plane = DataPlane::create(o, catalog.types());
  ASSERT_TRUE(plane.ok());
  markets.push_back(std::make_unique<DdsMarket>(**plane, "auctioneer", nullptr, nullptr, DdsMarket::Clock{},
                                                DdsMarketOptions{.bid_window = 3.0}));
  auctioneers.push_back(std::make_unique<Auctioneer>(*markets.back()));
  wait_for_peers(4);
  ASSERT_TRUE(test::wait_until([&] { return markets.back()->live_robots().size() >= 4; }, 10s));
  auto out = auctioneers.back()->run(TaskSpec{"report", "relay-data", {}}, 0.0);
  ASSERT_TRUE(out.ok()) << out.error().message();
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "far");
  EXPECT_DOUBLE_EQ(out->winner->cost, 25.0);
  bool refused_by_gateway = false;
  for (const std::string& r : out->refusals) refused_by_gateway |= r.find("bandwidth@gw2") != std::string::npos;
  EXPECT_TRUE(refused_by_gateway) << "near's 20 Mb/s do not fit on gw2's 10";
  EXPECT_TRUE(holds(gw, "far/relay"));
  EXPECT_EQ(state(far, "relay"), ActionState::kActive);
  EXPECT_EQ(state(near, "relay"), ActionState::kIdle);
  EXPECT_TRUE(holders(*nodes[1]).empty()) << "near's refused demands reserved nothing on gw2";
  // Given up, the relay lets go of the gateway's link.
  auctioneers.back()->release("report", 0.0);
  EXPECT_TRUE(test::wait_until([&] { return !holds(gw, "far/relay"); }, 5s));
  auctioneers.clear();
  markets.clear();
  plane->reset();
}

}  // namespace
}  // namespace comutar
