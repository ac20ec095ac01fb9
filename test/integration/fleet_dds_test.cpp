// Robots hosted on one DDS participant (DataPlane::host, issue #20): real robot nodes sharing a
// participant, each still its own robot on the wire. An outside participant sees each robot
// join and leave on its own; an auction with hosted and outside robots goes to the cheapest
// bid, and what is addressed to one hosted robot reaches only it; hosted robots coordinate
// (a relay's demands on a hosted gateway) through the same topics as robots of their own
// processes; and a hosted plane cannot speak for a robot it is not, nor be hosted twice.
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include "allocation/auction.hpp"
#include "distributed/dds_market.hpp"
#include "distributed/robot_node.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using namespace std::chrono_literals;

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class FleetDdsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain = test::unique_domain(140, 149);  // no other test uses them
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_demands")).ok());
    fleet = participant("fleet");
    outside = participant("auctioneer");
  }
  void TearDown() override {
    auctioneers.clear();
    markets.clear();
    nodes.clear();
    fleet.reset();
    others.clear();
    outside.reset();
  }
  std::unique_ptr<DataPlane> participant(const std::string& name, const std::string& recipient = {}, bool hosting = false) {
    DataPlaneOptions o;
    o.domain_id = domain;
    o.participant_name = name;
    o.liveliness_lease = 1.0;
    o.auction_recipient = recipient;
    o.hosting = hosting;
    auto p = DataPlane::create(o, catalog.types());
    EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().message());
    return p.ok() ? std::move(*p) : nullptr;
  }
  // A robot with one priced_task "p0" of `cost` (and `json_actions` more), hosted on `fleet`
  // unless `own` (a participant of its own).
  RobotNode& robot(const std::string& id, double cost, bool own = false, const std::string& more = {}) {
    const std::string json = R"({"id": ")" + id + R"(", "resources": {"bandwidth": {"capacity": 100}, "position": {}}, "actions": [)" +
                             R"({"name": "p0", "action": "priced_task", "params": {"cost": )" + std::to_string(cost) + "}}" +
                             more + "]}";
    RobotNodeOptions o;
    o.dds.domain_id = domain;
    o.dds.liveliness_lease = 1.0;
    o.market = options;
    o.demands = demand_options;
    if (!own) o.host = fleet.get();
    auto node = RobotNode::create(test::robot_manifest(json), catalog, Devices{}, o, wall_now);
    EXPECT_TRUE(node.ok()) << (node.ok() ? "" : node.error().message());
    nodes.push_back(std::move(*node));
    return *nodes.back();
  }
  Auctioneer& auctioneer() {
    markets.push_back(std::make_unique<DdsMarket>(*outside, "auctioneer", nullptr, nullptr, DdsMarket::Clock{}, options));
    auctioneers.push_back(std::make_unique<Auctioneer>(*markets.back()));
    return *auctioneers.back();
  }
  static std::set<std::string> ids(const DataPlane& plane) {
    std::set<std::string> out;
    for (const RobotPresence& r : plane.robots()) out.insert(r.robot_id);
    return out;
  }
  void wait_for(const std::set<std::string>& robots) {
    ASSERT_TRUE(test::wait_until([&] { return ids(*outside) == robots; }, 10s)) << ids(*outside).size();
    for (const std::string& r : robots) ASSERT_TRUE(test::wait_until([&] { return outside->auction_matched(r); }, 10s)) << r;
    for (auto& n : nodes) {
      ASSERT_TRUE(test::wait_until([&] { return n->market().live_robots().size() >= robots.size(); }, 10s)) << n->robot().id();
    }
  }
  static std::vector<std::string> holders(RobotNode& n) {
    MutexLock lock(n.mutex());
    return n.robot().ledger().holders();
  }
  static ActionState state(RobotNode& n, const std::string& inst) {
    MutexLock lock(n.mutex());
    return *n.robot().state(inst);
  }

  int domain = 0;
  Catalog catalog;
  PluginLoader loader{catalog};
  DdsMarketOptions options{.bid_window = 3.0, .award_window = 1.0, .max_window_factor = 1.0, .hold_timeout = 10.0,
                           .workers = 2};
  DemandExchangeOptions demand_options{.reply_timeout = 2.0, .lease = 1.5, .refresh = 0.2};
  std::mutex seen_mutex;
  std::vector<std::pair<PresenceChange, std::string>> seen;  // what `outside` heard, when a test listens
  std::unique_ptr<DataPlane> outside;  // the auctioneer's participant: another process, as it were
  std::vector<std::unique_ptr<DataPlane>> others;
  std::unique_ptr<DataPlane> fleet;  // the participant that hosts the robots
  std::vector<std::unique_ptr<RobotNode>> nodes;
  std::vector<std::unique_ptr<DdsMarket>> markets;
  std::vector<std::unique_ptr<Auctioneer>> auctioneers;
};

TEST_F(FleetDdsTest, EachHostedRobotJoinsAndLeavesOnItsOwn) {
  outside->on_presence([&](PresenceChange c, const RobotPresence& p) {
    std::lock_guard<std::mutex> lock(seen_mutex);
    seen.emplace_back(c, p.robot_id);
  });
  robot("a", 1);
  robot("b", 1);
  robot("c", 1);
  wait_for({"a", "b", "c"});
  EXPECT_EQ(ids(*fleet), (std::set<std::string>{"a", "b", "c"})) << "the host hears its own robots too";
  EXPECT_TRUE(outside->presence_conflicts().empty()) << "three names of one participant are no conflict";
  // b goes (its node destroyed): the others stay, and the outside sees b leave at once, not
  // after a lease (its presence writer is deleted, not silent).
  const auto start = std::chrono::steady_clock::now();
  nodes.erase(nodes.begin() + 1);
  ASSERT_TRUE(test::wait_until([&] { return ids(*outside) == std::set<std::string>{"a", "c"}; }, 10s));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  std::this_thread::sleep_for(1500ms);  // past the lease: a and c are still alive
  EXPECT_EQ(ids(*outside), (std::set<std::string>{"a", "c"}));
  std::lock_guard<std::mutex> lock(seen_mutex);
  EXPECT_EQ(std::count(seen.begin(), seen.end(), std::make_pair(PresenceChange::kLeft, std::string("b"))), 1);
  EXPECT_EQ(std::count_if(seen.begin(), seen.end(), [](const auto& e) { return e.first == PresenceChange::kLeft; }), 1);
}

TEST_F(FleetDdsTest, AnAuctionAmongHostedAndOutsideRobotsGoesToTheCheapestAndRepliesReachOnlyTheirRobot) {
  RobotNode& a = robot("a", 5);
  RobotNode& b = robot("b", 3);
  RobotNode& c = robot("c", 4, /*own=*/true);
  Auctioneer& auc = auctioneer();
  wait_for({"a", "b", "c"});
  const auto start = std::chrono::steady_clock::now();
  auto out = auc.run(TaskSpec{"t1", "priced", {}}, 0.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(out.ok()) << out.error().message();
  // Closed once all three answered, not at its window: the auctioneer waits for one reader per
  // participant, not per robot (two robots share the fleet's).
  EXPECT_LT(took, options.bid_window / 2);
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "b");
  EXPECT_EQ(out->bids.size(), 3u) << "two hosted robots and one of its own process answered";
  EXPECT_EQ(state(b, "p0"), ActionState::kActive);
  EXPECT_TRUE(test::wait_until([&] { return holders(a).empty() && holders(c).empty(); }, 5s));
  // The award and its acknowledgements were for b alone: a hosted robot is not handed what is
  // addressed to another (the fleet's participant does read them, as their writer).
  EXPECT_EQ(a.market().stats().overheard, 0u);
  EXPECT_EQ(c.market().stats().overheard, 0u);
  // A second task while b holds the first: c (4) is cheaper than a (5).
  auto second = auc.run(TaskSpec{"t2", "priced", {}}, 0.0);
  ASSERT_TRUE(second.ok() && second->winner.has_value());
  EXPECT_EQ(second->winner->bidder, "c");
  auc.release("t1", 0.0);
  auc.release("t2", 0.0);
  EXPECT_TRUE(test::wait_until([&] { return holders(b).empty() && holders(c).empty(); }, 5s));
}

// A hosting participant (as `comutar fleet` makes) filters its readers for the robots it hosts:
// its robots' bids to an auctioneer elsewhere are not delivered back to it, what is addressed to
// one of them still is, and once a robot goes, what is addressed to it is not.
TEST_F(FleetDdsTest, AHostingParticipantReadsOnlyWhatIsForTheRobotsItHosts) {
  fleet = participant("fleet", {}, /*hosting=*/true);
  std::mutex heard_mutex;
  std::vector<std::string> heard;  // addressed messages the fleet's participant read: "<kind> for <recipient>"
  fleet->on_auction([&](const AuctionMessage& m) {
    const std::string& to = recipient_of(m);
    if (to.empty()) return;
    const char* kind = std::holds_alternative<BidsMessage>(m)      ? "bids"
                       : std::holds_alternative<OfferMessage>(m)   ? "offer"
                       : std::holds_alternative<StartedMessage>(m) ? "started"
                                                                   : "other";
    std::lock_guard<std::mutex> lock(heard_mutex);
    heard.push_back(std::string(kind) + " for " + to);
  });
  auto count = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(heard_mutex);
    return std::count(heard.begin(), heard.end(), what);
  };
  robot("a", 5);
  robot("b", 3);
  RobotNode& c = robot("c", 4, /*own=*/true);
  Auctioneer& auc = auctioneer();
  wait_for({"a", "b", "c"});
  auto out = auc.run(TaskSpec{"t1", "priced", {}}, 0.0);
  ASSERT_TRUE(out.ok()) << out.error().message();
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "b");
  EXPECT_EQ(out->bids.size(), 3u) << "the auctioneer got every bid";
  EXPECT_EQ(count("bids for auctioneer"), 0) << "the hosted robots' own bids did not come back to their host";
  EXPECT_EQ(count("started for auctioneer"), 0);
  // What is addressed to a hosted robot passes; what is for a robot hosted nowhere here does not.
  // (Offers from c, a robot of its own participant.)
  auto offer = [&](const std::string& to, const std::string& request) {
    OfferMessage o;
    o.recipient = to;
    o.producer = "c";
    o.request_id = request;
    ASSERT_TRUE(c.plane().send_auction(o).ok());
  };
  offer("zz", "q1");
  offer("a", "q2");
  ASSERT_TRUE(test::wait_until([&] { return count("offer for a") == 1; }, 5s));
  EXPECT_EQ(count("offer for zz"), 0);
  // a goes: what is for it is filtered out from then on (b's, sent after it, arrives alone).
  nodes.erase(nodes.begin());
  ASSERT_TRUE(test::wait_until([&] { return ids(*outside).count("a") == 0; }, 10s));
  std::this_thread::sleep_for(300ms);  // the new filter reaches the outside writer
  offer("a", "q3");
  offer("b", "q4");
  ASSERT_TRUE(test::wait_until([&] { return count("offer for b") == 1; }, 5s));
  EXPECT_EQ(count("offer for a"), 1) << "the second offer for a, gone, was not delivered";
  auc.release("t1", 0.0);
}

TEST_F(FleetDdsTest, AJointRoundAcrossHostedRobotsAllocatesEveryTaskThatFits) {
  const std::string forty = R"(, {"name": "p1", "action": "priced_task", "params": {"cost": 2, "mbps": 40}})";
  std::vector<RobotNode*> robots;
  for (const char* id : {"a", "b", "c"}) robots.push_back(&robot(id, 1, false, forty));
  Auctioneer& auc = auctioneer();
  wait_for({"a", "b", "c"});
  std::vector<TaskSpec> tasks;
  for (int i = 0; i < 6; ++i) tasks.push_back(TaskSpec{"t" + std::to_string(i), "priced", {}});
  auto out = auc.run_rounds(tasks, 0.0, 5);
  ASSERT_TRUE(out.ok()) << out.error().message();
  EXPECT_EQ(out->allocated(), 6u) << "two instances on each of three hosted robots";
  for (RobotNode* r : robots) {
    EXPECT_TRUE(test::wait_until([&] { return holders(*r).size() == 2u; }, 5s)) << r->robot().id();
  }
}

// Coordination (paper Fig. 5) between two robots of one participant: the relay's demand travels
// on rt/comutar/demands to its hosted gateway, which admits it into its own ledger.
TEST_F(FleetDdsTest, AHostedRelaysDemandsAreAdmittedByItsHostedGateway) {
  RobotNode& gw = robot("gw", 1, false, R"(, {"name": "own", "action": "bandwidth_demand", "params": {"mbps": 60}})");
  RobotNode& src = robot("src", 1, false,
                         R"(, {"name": "relay", "action": "remote_bandwidth_demand", "params": {"gateway": "gw", "mbps": 30}})"
                         R"(, {"name": "big", "action": "remote_bandwidth_demand", "params": {"gateway": "gw", "mbps": 20}})");
  wait_for({"gw", "src"});
  ASSERT_TRUE(gw.activate("own", wall_now()).ok());
  Status relay = src.activate("relay", wall_now());
  ASSERT_TRUE(relay.ok()) << relay.message();
  EXPECT_EQ(gw.demands().guests(), std::vector<std::string>{"src/relay"});
  Status big = src.activate("big", wall_now());
  ASSERT_FALSE(big.ok()) << "60 + 30 + 20 > 100 Mb/s on the gateway";
  EXPECT_NE(big.message().find("bandwidth@gw"), std::string::npos) << big.message();
  src.stop(wall_now());
  EXPECT_TRUE(test::wait_until([&] { return gw.demands().guests().empty(); }, 5s)) << "released by its holder";
}

TEST_F(FleetDdsTest, AHostedPlaneSpeaksOnlyForItsOwnRobot) {
  auto hosted = fleet->host("a");
  ASSERT_TRUE(hosted.ok()) << hosted.error().message();
  // It cannot announce another robot, nor be hosted twice.
  RobotPresence other;
  other.robot_id = "b";
  Status wrong = (*hosted)->announce(other);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("cannot announce robot 'b'"), std::string::npos) << wrong.message();
  auto twice = fleet->host("a");
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().code(), ErrorCode::kAlreadyExists);
  // A participant whose auction readers are filtered for one robot cannot host others.
  others.push_back(participant("r9", "r9"));
  auto filtered = others.back()->host("x");
  ASSERT_FALSE(filtered.ok());
  EXPECT_NE(filtered.error().message().find("only what is for 'r9'"), std::string::npos) << filtered.error().message();
  // Nor can a participant be made hosting and filtered for one robot at once.
  DataPlaneOptions both;
  both.domain_id = domain;
  both.hosting = true;
  both.auction_recipient = "r8";
  auto contradictory = DataPlane::create(both, catalog.types());
  ASSERT_FALSE(contradictory.ok());
  EXPECT_NE(contradictory.error().message().find("hosting with an auction recipient"), std::string::npos)
      << contradictory.error().message();
  // The name of a robot another participant holds stays that participant's: a hosted presence
  // of it is refused and reported.
  robot("c", 4, /*own=*/true);
  // (Heard first by both: the first presence of a name heard holds it.)
  ASSERT_TRUE(test::wait_until([&] { return ids(*fleet).count("c") == 1 && ids(*outside).count("c") == 1; }, 10s));
  auto impostor = fleet->host("c");
  ASSERT_TRUE(impostor.ok());
  RobotPresence c;
  c.robot_id = "c";
  ASSERT_TRUE((*impostor)->announce(c).ok());
  ASSERT_TRUE(test::wait_until([&] { return !outside->presence_conflicts().empty(); }, 10s));
  EXPECT_EQ(outside->presence_conflicts().front().robot, "c");
  // And a bid the fleet's participant writes in c's name is dropped: c's real bid wins.
  DataPlane* forger = hosted->get();
  forger->on_auction([forger](const AuctionMessage& m) {
    const auto* a = std::get_if<AnnounceMessage>(&m);
    if (a == nullptr) return;
    BidsMessage b{a->auctioneer, "c", a->auction_id, RoundKind::kSingleTask, {}};
    b.answers.push_back({a->tasks.at(0).task_id, BidsMessage::Answer::kBid, "p0", 0.0, {"c/p0"}, true, ""});
    std::thread([forger, b] { (void)forger->send_auction(b); }).detach();
  });
  robot("a2", 9);
  Auctioneer& auc = auctioneer();
  wait_for({"a2", "c"});
  auto out = auc.run(TaskSpec{"t", "priced", {}}, 0.0);
  forger->on_auction({});
  ASSERT_TRUE(out.ok()) << out.error().message();
  std::string said;
  for (const auto& r : out->refusals) said += "\n  refusal: " + r;
  for (const auto& b : out->bids) said += "\n  bid: " + b.bidder + " " + std::to_string(b.cost);
  ASSERT_TRUE(out->winner.has_value()) << out->bids.size() << " bids" << said;
  EXPECT_EQ(out->winner->bidder, "c");
  EXPECT_DOUBLE_EQ(out->winner->cost, 4.0) << "c's own bid, not the forged one";
  std::this_thread::sleep_for(100ms);  // the forger's last send has returned
}

}  // namespace
}  // namespace comutar
