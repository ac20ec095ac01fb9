// The auction over DDS (DdsMarket): real robot nodes, each with its own DDS participant, and an
// auctioneer on another participant. The cheapest bid wins and the round closes as soon as every
// live robot has answered; and each bad input or fault the protocol meets ends with a clear
// outcome and nothing left reserved: absurd bids, bids for rounds that do not exist, an award to
// a robot that died, an offer that comes too late or is never taken, a robot leaving mid-round,
// two auctioneers announcing one task id, and many tasks announced at once, in separate rounds
// or in one joint round (with absurd answers and a winner that never starts).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "allocation/auction.hpp"
#include "distributed/dds_market.hpp"
#include "distributed/robot_node.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using namespace std::chrono_literals;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A participant that pretends to be a robot: it announces itself and answers auction messages
// as `respond` says, which is how a faulty or malicious peer is played.
struct FakeRobot {
  std::unique_ptr<DataPlane> plane;
  std::mutex mutex;
  std::vector<AuctionMessage> seen;  // every message addressed to it, or to everyone
  std::function<std::optional<AuctionMessage>(const AuctionMessage&)> respond;
  std::atomic<int> delay_ms{0};  // before each reply: a slow link, or a retransmission

  FakeRobot(const std::string& id, int domain, const InformationTypeRegistry& types, bool present = true) : id_(id) {
    DataPlaneOptions o;
    o.domain_id = domain;
    o.participant_name = id;
    o.liveliness_lease = 1.0;
    auto p = DataPlane::create(o, types);
    EXPECT_TRUE(p.ok());
    plane = std::move(*p);
    plane->on_auction([this, id](const AuctionMessage& m) {
      if (sender_of(m) == id || (!recipient_of(m).empty() && recipient_of(m) != id)) return;
      std::function<std::optional<AuctionMessage>(const AuctionMessage&)> r;
      {
        std::lock_guard<std::mutex> lock(mutex);
        seen.push_back(m);
        r = respond;
      }
      if (!r) return;
      if (auto reply = r(m)) {
        set_sender(*reply, id);
        std::thread([p = plane.get(), reply = *reply, d = std::chrono::milliseconds(delay_ms.load())] {
          std::this_thread::sleep_for(d);
          (void)p->send_auction(reply);
        }).detach();
      }
    });
    if (present) appear();
  }
  // Announces it (a fake made absent: its presence is heard only now).
  void appear() {
    RobotPresence presence;
    presence.robot_id = id_;
    EXPECT_TRUE(plane->announce(presence).ok());
  }
  ~FakeRobot() { plane->on_auction({}); }
  std::string id_;
  template <class Message>
  std::size_t count(bool (*which)(const Message&) = [](const Message&) { return true; }) {
    std::lock_guard<std::mutex> lock(mutex);
    return std::count_if(seen.begin(), seen.end(), [&](const AuctionMessage& m) {
      const auto* x = std::get_if<Message>(&m);
      return x != nullptr && which(*x);
    });
  }
  // Waits until every participant's readers of the coalition topics are matched with this
  // fake's writers, since it sends raw messages.
  bool matched_with(std::size_t participants) {
    return test::wait_until(
        [&] {
          return plane->auction_readers(AuctionTopic::kRequest) >= participants &&
                 plane->auction_readers(AuctionTopic::kOffer) >= participants &&
                 plane->auction_readers(AuctionTopic::kRelease) >= participants;
        },
        10s);
  }
};

// A bid for the single-task announcement `m` at `cost` from a fake.
BidsMessage bid_for(const AnnounceMessage& m, double cost, const std::string& fake) {
  BidsMessage b{m.auctioneer, {}, m.auction_id, RoundKind::kSingleTask, {}};
  b.answers.push_back({m.tasks.at(0).task_id, BidsMessage::Answer::kBid, "p0", cost, {fake + "/p0"}, true, ""});
  return b;
}

// `respond` for a fake that answers every single-task announcement with `answer`.
template <class F>
std::function<std::optional<AuctionMessage>(const AuctionMessage&)> on_announce(F answer) {
  return [answer](const AuctionMessage& m) -> std::optional<AuctionMessage> {
    const auto* a = std::get_if<AnnounceMessage>(&m);
    if (a == nullptr || a->round != RoundKind::kSingleTask) return std::nullopt;
    return answer(*a);
  };
}

class AuctionDdsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain = test::unique_domain(160, 187);  // coordination_dds_tests from 188
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_demands")).ok());
    ASSERT_TRUE(loader.load(test::plugin_file("comutar_localize")).ok());
    DataPlaneOptions o;
    o.domain_id = domain;
    o.participant_name = "auctioneer";
    o.liveliness_lease = 1.0;
    auto p = DataPlane::create(o, catalog.types());
    ASSERT_TRUE(p.ok()) << p.error().message();
    plane = std::move(*p);
  }
  void TearDown() override {
    auctioneers.clear();
    markets.clear();
    nodes.clear();
    planes.clear();
  }
  // A robot node with `capacity` Mb/s and priced_task instances p0..p(n-1).
  RobotNode& priced_node(const std::string& id, double capacity, const std::vector<std::string>& params,
                         bool with_localize = false) {
    std::string json = R"({"id": ")" + id + R"(", "resources": {"bandwidth": {"capacity": )" + std::to_string(capacity) +
                       R"(}, "cpu": {"capacity": 4}}, "actions": [)";
    for (std::size_t i = 0; i < params.size(); ++i) {
      json += (i ? ", " : "") + std::string(R"({"name": "p)") + std::to_string(i) + R"(", "action": "priced_task", "params": )" +
              params[i] + "}";
    }
    if (with_localize) json += std::string(params.empty() ? "" : ", ") + R"({"name": "localize", "action": "localize"})";
    json += "]}";
    RobotNodeOptions o;
    o.dds.domain_id = domain;
    o.dds.liveliness_lease = 1.0;
    o.market = options;
    auto node = RobotNode::create(test::robot_manifest(json), catalog, Devices{}, o, {});
    EXPECT_TRUE(node.ok()) << (node.ok() ? "" : node.error().message());
    nodes.push_back(std::move(*node));
    return *nodes.back();
  }
  // The first auctioneer uses `plane`; others have participants of their own (other processes).
  Auctioneer& auctioneer(const std::string& id = "auctioneer") {
    DataPlane* p = plane.get();
    if (!markets.empty()) {
      DataPlaneOptions o;
      o.domain_id = domain;
      o.participant_name = id;
      auto extra = DataPlane::create(o, catalog.types());
      EXPECT_TRUE(extra.ok());
      planes.push_back(std::move(*extra));
      p = planes.back().get();
    }
    markets.push_back(std::make_unique<DdsMarket>(*p, id, nullptr, nullptr, DdsMarket::Clock{}, options));
    auctioneers.push_back(std::make_unique<Auctioneer>(*markets.back()));
    return *auctioneers.back();
  }
  // n robots present, and each matched with the auctioneer both ways on every auction topic: a
  // fake's raw bid sent before its writer is matched is lost (CI once saw a ghost's bids missed).
  void wait_for_robots(std::size_t n) {
    ASSERT_TRUE(test::wait_until([&] { return plane->robots().size() >= n; }, 10s)) << plane->robots().size();
    for (auto& m : markets) ASSERT_TRUE(test::wait_until([&] { return m->live_robots().size() >= n; }, 10s));
    for (const RobotPresence& r : plane->robots()) {
      ASSERT_TRUE(test::wait_until([&] { return plane->auction_matched(r.robot_id); }, 10s)) << r.robot_id;
    }
  }
  static std::vector<std::string> holders(RobotNode& n) {
    MutexLock lock(n.mutex());
    return n.robot().ledger().holders();
  }
  // A robot node with one quick_task instance "q" that takes `ticks` steps to finish.
  RobotNode& quick_node(const std::string& id, int ticks = 100000, QueryService::Clock clock = {}) {
    RobotNodeOptions o;
    o.dds.domain_id = domain;
    o.dds.liveliness_lease = 1.0;
    o.market = options;
    const std::string json = R"({"id": ")" + id + R"(", "resources": {"bandwidth": {"capacity": 100}}, "actions": [)" +
                             R"({"name": "q", "action": "quick_task", "params": {"ticks": )" + std::to_string(ticks) + "}}]}";
    auto node = RobotNode::create(test::robot_manifest(json), catalog, Devices{}, o, std::move(clock));
    EXPECT_TRUE(node.ok()) << (node.ok() ? "" : node.error().message());
    nodes.push_back(std::move(*node));
    return *nodes.back();
  }
  static bool held_still(RobotNode& n) {
    MutexLock lock(n.mutex());
    return n.robot().holds_still();
  }
  static double progress(RobotNode& n, const std::string& inst = "q") {
    MutexLock lock(n.mutex());
    return n.robot().progress(inst);
  }
  static ActionState state(RobotNode& n, const std::string& inst) {
    MutexLock lock(n.mutex());
    return *n.robot().state(inst);
  }
  static TaskSpec task(const std::string& id, Parameters params = {}) { return TaskSpec{id, "priced", std::move(params)}; }
  // Three robots of 100 Mb/s, each with three 40 Mb/s task instances: two fit per robot, six in all.
  std::vector<RobotNode*> three_robots_for_six_tasks() {
    std::vector<RobotNode*> robots;
    for (const char* id : {"a", "b", "c"}) {
      robots.push_back(&priced_node(id, 100, {R"({"cost": 1, "mbps": 40})", R"({"cost": 2, "mbps": 40})",
                                              R"({"cost": 3, "mbps": 40})"}));
    }
    return robots;
  }
  // Counts, every millisecond until stopped, the resources of `robots` found over capacity.
  class OverbookingWatch {
   public:
    explicit OverbookingWatch(std::vector<RobotNode*> robots) : robots_(std::move(robots)), thread_([this] { run(); }) {}
    ~OverbookingWatch() { stop(); }
    int stop() {
      done_ = true;
      if (thread_.joinable()) thread_.join();
      return overbooked_;
    }

   private:
    void run() {
      while (!done_) {
        for (RobotNode* r : robots_) {
          MutexLock lock(r->mutex());
          for (const ResourceUsage& u : r->robot().ledger().usage(0.0)) {
            if (std::get<double>(u.load) > std::get<double>(u.capacity) + 1e-9) ++overbooked_;
          }
        }
        std::this_thread::sleep_for(1ms);
      }
    }
    std::vector<RobotNode*> robots_;
    std::atomic<bool> done_{false};
    std::atomic<int> overbooked_{0};
    std::thread thread_;
  };

  int domain = 0;
  Catalog catalog;
  PluginLoader loader{catalog};
  // Fixed windows (a factor of 1: nothing learnt) for the tests that time rounds; the test of
  // the learnt windows sets its own.
  DdsMarketOptions options{.bid_window = 3.0, .award_window = 1.0, .max_window_factor = 1.0, .hold_timeout = 10.0,
                           .workers = 4};
  std::unique_ptr<DataPlane> plane;
  std::vector<std::unique_ptr<DataPlane>> planes;
  std::vector<std::unique_ptr<RobotNode>> nodes;
  std::vector<std::unique_ptr<DdsMarket>> markets;
  std::vector<std::unique_ptr<Auctioneer>> auctioneers;
};

TEST_F(AuctionDdsTest, CheapestBidWinsAndTheRoundClosesOnceEveryRobotAnswered) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  RobotNode& r2 = priced_node("r2", 100, {R"({"cost": 3})"});
  RobotNode& r3 = priced_node("r3", 10, {R"({"cost": 1, "mbps": 50})"});  // cheapest, but 50 Mb/s do not fit
  Auctioneer& a = auctioneer();
  wait_for_robots(3);
  const auto start = std::chrono::steady_clock::now();
  auto out = a.run(task("t1"), 0.0);
  const double took = seconds_since(start);
  ASSERT_TRUE(out.ok()) << out.error().message();
  ASSERT_TRUE(out->winner.has_value());
  std::string refusals;  // said when an assertion fails: which robot refused, and why
  for (const auto& r : out->refusals) refusals += "\n  refusal: " + r;
  EXPECT_EQ(out->winner->bidder, "r2") << "after " << took << " s" << refusals;
  EXPECT_DOUBLE_EQ(out->winner->cost, 3.0);
  EXPECT_EQ(out->bids.size(), 2u);
  ASSERT_EQ(out->refusals.size(), 1u) << refusals;
  EXPECT_NE(out->refusals[0].find("bandwidth"), std::string::npos) << out->refusals[0];
  EXPECT_LT(took, options.bid_window) << "the round closes when all three answered, not at its window";
  EXPECT_GE(out->messages, 6u) << "announce, three answers, award, started";
  EXPECT_EQ(state(r2, "p0"), ActionState::kActive);
  EXPECT_EQ(holders(r2), std::vector<std::string>{"r2/p0"});
  EXPECT_TRUE(test::wait_until([&] { return holders(r1).empty() && holders(r3).empty(); }, 5s))
      << "the losers' tentative reservations are released";
  EXPECT_EQ(state(r1, "p0"), ActionState::kIdle);
  // The others' bids and the winner's confirmation were never delivered to r1 (a content filter
  // on its auction reader, applied by the writers).
  EXPECT_EQ(r1.market().stats().overheard, 0u);
  // The task was handed over: the same id is not auctioned again while it is held.
  auto again = a.run(task("t1"), 0.0);
  EXPECT_FALSE(again.ok());
  // Given up, every member releases it.
  a.release("t1", 0.0);
  EXPECT_TRUE(test::wait_until([&] { return holders(r2).empty(); }, 5s));
}

// The bid window adapts (issue #16). It starts at its ceiling (3 x the configured window) and
// comes down to the configured one as prompt answers are measured; then a robot whose bids take
// 0.6 s (a slow link, or answers repaired by retransmission under loss) misses the 0.3 s window
// once, and its late bid teaches the market, whose next window waits for it.
TEST_F(AuctionDdsTest, TheBidWindowGrowsToTheDelaysItMeasuresWithinItsCeiling) {
  options.bid_window = 0.3;
  options.max_window_factor = 3.0;
  FakeRobot slow("slow", domain, catalog.types());
  slow.respond = on_announce([](const AnnounceMessage& m) { return bid_for(m, 2.0, "slow"); });
  auctioneer();
  DdsMarket& market = *markets.back();
  wait_for_robots(1);
  ASSERT_TRUE(slow.matched_with(2));
  EXPECT_DOUBLE_EQ(market.bid_window(), 0.9) << "nothing measured yet: the ceiling";
  for (int i = 0; i < 40 && market.bid_window() > 0.3; ++i) {
    auto prompt = market.collect_bids(task("p" + std::to_string(i)), 0.0, {});
    ASSERT_EQ(prompt.size(), 1u);
    ASSERT_TRUE(prompt[0].bid.has_value()) << prompt[0].why;
    market.award("p" + std::to_string(i), std::nullopt, 0.0);
  }
  EXPECT_DOUBLE_EQ(market.bid_window(), 0.3) << "prompt answers bring it down to the configured window";
  slow.delay_ms = 600;
  auto first = market.collect_bids(task("t0"), 0.0, {});
  ASSERT_EQ(first.size(), 1u);
  EXPECT_FALSE(first[0].bid.has_value());
  EXPECT_EQ(first[0].why, "no answer within 0.3 s");
  ASSERT_TRUE(test::wait_until([&] { return market.bid_window() > 0.6; }, 3s)) << market.bid_window();
  EXPECT_LE(market.bid_window(), 0.9 + 1e-9);
  auto second = market.collect_bids(task("t1"), 0.0, {});
  ASSERT_EQ(second.size(), 1u);
  ASSERT_TRUE(second[0].bid.has_value()) << second[0].why;
  EXPECT_EQ(second[0].bid->bidder, "slow");
  market.award("t0", std::nullopt, 0.0);
  market.award("t1", std::nullopt, 0.0);
}

// Withdrawals are idempotent (issue #16): a withdraw names the round it withdraws, so one that
// comes late or twice (here: resent by another participant after the task was awarded again to
// the same robot) leaves the newer award alone; the withdraw of that round releases it.
TEST_F(AuctionDdsTest, AWithdrawOfAnEarlierRoundLeavesANewerAwardAlone) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  FakeRobot late("late", domain, catalog.types());
  Auctioneer& a = auctioneer();
  wait_for_robots(2);
  ASSERT_TRUE(late.matched_with(3));
  auto first = a.run(task("t1"), 0.0);
  ASSERT_TRUE(first.ok() && first->winner) << (first.ok() ? "no winner" : first.error().message());
  const std::string earlier = first->winner->round;
  a.release("t1", 0.0);
  ASSERT_TRUE(test::wait_until([&] { return holders(r1).empty(); }, 5s)) << "the withdraw of its round releases it";
  auto second = a.run(task("t1"), 0.0);
  ASSERT_TRUE(second.ok() && second->winner) << (second.ok() ? "no winner" : second.error().message());
  ASSERT_NE(second->winner->round, earlier);
  ASSERT_EQ(holders(r1), std::vector<std::string>{"r1/p0"});
  // The auctioneer's own participant sends them, late.
  ASSERT_TRUE(plane->send_auction(WithdrawMessage{"t1", "auctioneer", earlier}).ok());
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(holders(r1), std::vector<std::string>{"r1/p0"}) << "a late withdraw of round " << earlier;
  EXPECT_EQ(state(r1, "p0"), ActionState::kActive);
  ASSERT_TRUE(plane->send_auction(WithdrawMessage{"t1", "auctioneer", second->winner->round}).ok());
  EXPECT_TRUE(test::wait_until([&] { return holders(r1).empty(); }, 5s)) << "the withdraw of the current round";
}

TEST_F(AuctionDdsTest, AbsurdBidsAreRefusedAndBidsForNoOpenRoundAreDropped) {
  RobotNode& sane = priced_node("sane", 100, {R"({"cost": 7})"});
  FakeRobot nan("nan", domain, catalog.types());
  FakeRobot inf("inf", domain, catalog.types());
  FakeRobot neg("neg", domain, catalog.types());
  FakeRobot other("other_task", domain, catalog.types());
  auto answer = [](double cost, const std::string& id) {
    return on_announce([cost, id](const AnnounceMessage& m) { return bid_for(m, cost, id); });
  };
  nan.respond = answer(std::nan(""), "nan");
  inf.respond = answer(HUGE_VAL, "inf");
  neg.respond = answer(-4.0, "neg");
  other.respond = on_announce([](const AnnounceMessage& m) {
    BidsMessage b = bid_for(m, 0.5, "other_task");
    b.answers[0].task_id = "some_other_task";  // inside the round, but for another task
    return b;
  });
  Auctioneer& a = auctioneer();
  wait_for_robots(5);
  auto out = a.run(task("t"), 0.0);
  ASSERT_TRUE(out.ok());
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "sane");
  int invalid = 0;
  for (const std::string& r : out->refusals) invalid += r.find("invalid bid") != std::string::npos;
  EXPECT_EQ(invalid, 4) << "NaN, infinite, negative and wrong-task bids";
  EXPECT_EQ(holders(sane), std::vector<std::string>{"sane/p0"});

  // A bid for a round nobody opened (or one already closed) is counted and dropped.
  const auto before = markets.back()->stats().stray;
  BidsMessage stray{"auctioneer", "nan", "auctioneer/999", RoundKind::kSingleTask, {}};
  stray.answers.push_back({"does_not_exist", BidsMessage::Answer::kBid, "p0", 1.0, {"nan/p0"}, true, ""});
  ASSERT_TRUE(nan.plane->send_auction(stray).ok());
  EXPECT_TRUE(test::wait_until([&] { return markets.back()->stats().stray > before; }, 5s));
  EXPECT_EQ(a.awarded().count("does_not_exist"), 0u);
}

TEST_F(AuctionDdsTest, AnAwardToARobotThatDiedIsWithdrawnAndNothingStaysReserved) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  auto ghost = std::make_unique<FakeRobot>("ghost", domain, catalog.types());
  // The cheapest bid; then it never says it started.
  ghost->respond = on_announce([](const AnnounceMessage& m) { return bid_for(m, 0.1, "ghost"); });
  Auctioneer& a = auctioneer();
  wait_for_robots(2);
  auto out = a.run(task("t"), 0.0);
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE(out->winner.has_value()) << "a winner that does not start does not hold the task";
  bool said = false;
  for (const std::string& r : out->refusals) said = said || r.find("did not start") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_TRUE(test::wait_until([&] { return holders(r1).empty(); }, 5s)) << "r1's losing bid is released";
  EXPECT_TRUE(a.awarded().empty());
  // The ghost's process dies; the task is announced again and the live robot takes it.
  ghost.reset();
  ASSERT_TRUE(test::wait_until([&] { return plane->robots().size() == 1; }, 10s));
  auto retry = a.run(task("t"), 0.0);
  ASSERT_TRUE(retry.ok());
  ASSERT_TRUE(retry->winner.has_value());
  EXPECT_EQ(retry->winner->bidder, "r1");
  EXPECT_EQ(state(r1, "p0"), ActionState::kActive);
}

// A winner whose presence the auctioneer has not heard yet (a dispatcher just started, the
// presence sample still in flight) is waited for: its start report counts, and the award is not
// voided as if its robot were gone (dispatcher_standby once saw a task started twice so).
TEST_F(AuctionDdsTest, AWinnerWhosePresenceIsHeardJustAfterTheAwardStartsIt) {
  FakeRobot late("late", domain, catalog.types(), /*present=*/false);
  late.respond = [](const AuctionMessage& m) -> std::optional<AuctionMessage> {
    const auto* w = std::get_if<AwardMessage>(&m);
    if (w == nullptr || w->awards.empty() || w->awards.front().bidder != "late") return std::nullopt;
    return StartedMessage{w->auctioneer, {}, w->auction_id, RoundKind::kSingleTask, {{w->awards.front().task_id, {}}}};
  };
  DdsMarket market(*plane, "auctioneer", nullptr, nullptr, DdsMarket::Clock{}, options);
  ASSERT_TRUE(late.matched_with(2));
  std::thread appear([&] {
    std::this_thread::sleep_for(300ms);
    late.appear();
  });
  const auto failed = market.award("t", Bid{"t", "late", "p0", {"late/p0"}, 1.0, "auctioneer/r1", true}, 0.0);
  appear.join();
  EXPECT_TRUE(failed.empty()) << failed.front();
  EXPECT_EQ(late.count<AwardMessage>(), 1u);
}

// A holder cut off from its supervisor (its participant goes: a partition, or a restart) holds
// its task still within the lease of its last acknowledged report: its members are not stepped
// and it does not move, but it keeps what it holds. A supervisor that confirms the same holding
// again (a dispatcher restarted on its store) acknowledges its reports, and it goes on.
TEST_F(AuctionDdsTest, ACutOffHolderHoldsStillAndGoesOnOnceItsHoldingIsAcknowledgedAgain) {
  options.holder_lease = 2.0;  // the auctioneer's (what `comutar dispatcher` sets by default)
  RobotNode& r1 = quick_node("r1");
  Auctioneer& a = auctioneer();
  wait_for_robots(1);
  auto out = a.run(TaskSpec{"t", "quick", {}}, 0.0);
  ASSERT_TRUE(out.ok() && out->winner.has_value());
  const Bid holder = *out->winner;
  const auto start = std::chrono::steady_clock::now();
  auto mission = [&] { return seconds_since(start); };
  auto step_for = [&](double seconds, DdsTaskObserver* supervisor) {
    const double until = mission() + seconds;
    while (mission() < until) {
      r1.step(mission());
      if (supervisor != nullptr) (void)supervisor->intact(holder, mission(), 5.0);
      std::this_thread::sleep_for(20ms);
    }
  };
  {
    DdsTaskObserver observer(*markets.back());
    step_for(4.0, &observer);  // twice the lease
    EXPECT_TRUE(markets.back()->fenced("t")) << "a lease was granted in the last 2 s";
  }
  EXPECT_FALSE(held_still(r1)) << "acknowledged: the holder goes on";
  EXPECT_GT(progress(r1), 0.0);
  // Cut off: the supervisor's participant goes, and nothing acknowledges the reports any more.
  const auto cut = std::chrono::steady_clock::now();
  auctioneers.clear();
  markets.clear();
  std::optional<double> held_after;
  while (!held_after && std::chrono::steady_clock::now() - cut < 6s) {
    r1.step(mission());
    if (held_still(r1)) held_after = seconds_since(cut);
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(held_after.has_value()) << "a holder cut off from its supervisor goes on with its task";
  EXPECT_LE(*held_after, options.holder_lease + 0.2) << "within the lease of its last acknowledged report";
  EXPECT_EQ(holders(r1).size(), 1u) << "held still, not let go: its supervisor may be restarting";
  EXPECT_EQ(state(r1, "q"), ActionState::kActive);
  const double before = progress(r1);
  step_for(1.0, nullptr);
  EXPECT_EQ(progress(r1), before) << "a held member is not stepped";
  // The supervisor is back (a dispatcher restarted on its store supervises the same holding).
  auctioneer("restarted");
  DdsTaskObserver observer(*markets.back());
  ASSERT_TRUE(test::wait_until([&] { return markets.back()->live_robots().count("r1") == 1; }, 10s));
  const auto back = std::chrono::steady_clock::now();
  while (held_still(r1) && std::chrono::steady_clock::now() - back < 5s) step_for(0.05, &observer);
  EXPECT_FALSE(held_still(r1)) << "acknowledged again: the holder goes on";
  EXPECT_LE(seconds_since(back), 2.0) << "within a report or two";
  step_for(0.5, &observer);
  EXPECT_GT(progress(r1), before);
}

// Cut off right after the award, before any report was acknowledged: the holding is leased from
// when the robot bid (the award says the auctioneer's lease), and the task fenced from when it
// was awarded, so the holder holds still before the task can be awarded again.
TEST_F(AuctionDdsTest, AHolderNeverAcknowledgedHoldsStillWithinTheLeaseOfItsBid) {
  options.holder_lease = 2.0;
  RobotNode& r1 = quick_node("r1");
  Auctioneer& a = auctioneer();
  wait_for_robots(1);
  const auto asked = std::chrono::steady_clock::now();
  auto out = a.run(TaskSpec{"t", "quick", {}}, 0.0);
  ASSERT_TRUE(out.ok() && out->winner.has_value());
  EXPECT_TRUE(markets.back()->fenced("t")) << "fenced from the award on";
  auctioneers.clear();
  markets.clear();
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(test::wait_until(
      [&] {
        r1.step(seconds_since(start));
        return held_still(r1);
      },
      5s))
      << "a holder never acknowledged runs on unfenced";
  EXPECT_LE(seconds_since(asked), options.holder_lease + 0.2) << "within the lease from its bid";
  EXPECT_EQ(holders(r1).size(), 1u);
}

// While the world stands still (the simulator's clock does not move: a round is open there) the
// robot does not step; its last reports are sent again, so its lease holds and it does not
// stand held still when the world moves on. A robot whose clock moves but whose loop does not
// step (stuck) sends nothing, and its lease lapses.
TEST_F(AuctionDdsTest, AHolderWhoseWorldStandsStillKeepsItsLeaseButAStuckOneDoesNot) {
  options.holder_lease = 2.0;
  auto clock = std::make_shared<std::atomic<double>>(1.0);
  RobotNode& r1 = quick_node("r1", 100000, [clock] { return clock->load(); });
  Auctioneer& a = auctioneer();
  DdsMarket& market = *markets.back();
  DdsTaskObserver observer(market);
  wait_for_robots(1);
  auto out = a.run(TaskSpec{"t", "quick", {}}, 1.0);
  ASSERT_TRUE(out.ok() && out->winner.has_value());
  for (int i = 0; i < 40; ++i) {  // 2 s of steps, supervised
    clock->store(clock->load() + 0.05);
    r1.step(clock->load());
    ASSERT_TRUE(observer.intact(*out->winner, clock->load(), 5.0).ok());
    std::this_thread::sleep_for(50ms);
  }
  const auto stood = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - stood < 3500ms) {  // the world stands still: no step
    (void)observer.intact(*out->winner, clock->load(), 5.0);
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(market.latest_report("r1").has_value());
  EXPECT_LT(seconds_since(market.latest_report("r1")->received_wall), 1.0) << "its last reports are sent again";
  r1.step(clock->load());
  EXPECT_FALSE(held_still(r1)) << "its lease held while the world stood still";
  // Stuck: the clock moves on, the loop does not step.
  const auto stuck = std::chrono::steady_clock::now();
  std::optional<double> held_after;
  while (!held_after && std::chrono::steady_clock::now() - stuck < 5s) {
    clock->store(clock->load() + 0.05);
    (void)observer.intact(*out->winner, clock->load(), 5.0);
    std::this_thread::sleep_for(50ms);
    if (seconds_since(stuck) > 2.5) {
      r1.step(clock->load());  // it steps at last: past its lease
      if (held_still(r1)) held_after = seconds_since(stuck);
    }
  }
  EXPECT_TRUE(held_after.has_value()) << "a stuck robot's lease was kept alive";
}

// A holder cut off while its task was awarded to another robot missed the withdraw. Held still,
// it reports on the old round; the supervisor answers such a report with the withdraw again,
// and the holder lets go.
TEST_F(AuctionDdsTest, AHolderThatMissedItsWithdrawLetsGoOnceItsSupervisorHearsIt) {
  options.holder_lease = 2.0;
  RobotNode& r1 = quick_node("r1");
  Auctioneer& a = auctioneer();
  wait_for_robots(1);
  auto out = a.run(TaskSpec{"t", "quick", {}}, 0.0);
  ASSERT_TRUE(out.ok() && out->winner.has_value());
  const Bid holder = *out->winner;
  const auto start = std::chrono::steady_clock::now();
  {
    DdsTaskObserver observer(*markets.back());
    ASSERT_TRUE(test::wait_until(
        [&] {
          r1.step(seconds_since(start));
          (void)observer.intact(holder, seconds_since(start), 5.0);
          return markets.back()->fenced("t");
        },
        5s));
  }
  auctioneers.clear();  // cut off while the task goes to another robot
  markets.clear();
  ASSERT_TRUE(test::wait_until(
      [&] {
        r1.step(seconds_since(start));
        return held_still(r1);
      },
      5s));
  auctioneer("auctioneer");  // restarted on its store: the same id
  const Bid successor{"t", "r2", "p0", {"r2/p0"}, 1.0, holder.round + "-again", true};
  markets.back()->confirm_holding(successor, true);
  const auto heard = std::chrono::steady_clock::now();
  ASSERT_TRUE(test::wait_until(
      [&] {
        r1.step(seconds_since(start));
        return holders(r1).empty();
      },
      10s))
      << "a holder of a superseded round keeps it";
  EXPECT_LE(seconds_since(heard), 3.0);
  EXPECT_NE(state(r1, "q"), ActionState::kActive);
}

// Without a holder lease (`comutar dispatcher --holder-lease 0`, and an auctioneer such as
// `comutar announce` that supervises nothing), nothing is acknowledged or fenced, and a holder
// whose supervisor went goes on with its task.
TEST_F(AuctionDdsTest, WithoutAHolderLeaseAHolderKeepsItsTaskWhenItsSupervisorGoes) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  Auctioneer& a = auctioneer();
  DdsMarket& market = *markets.back();
  DdsTaskObserver observer(market);
  wait_for_robots(1);
  auto out = a.run(task("t"), 0.0);
  ASSERT_TRUE(out.ok() && out->winner.has_value());
  double t = 0.0;
  for (int i = 0; i < 100; ++i, t += 0.05) {  // 2 s of reports, watched
    r1.step(t);
    ASSERT_TRUE(observer.intact(*out->winner, t, 5.0).ok());
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_FALSE(market.fenced("t"));
  auctioneers.clear();
  markets.clear();
  for (int i = 0; i < 150; ++i, t += 0.05) {  // 3 s alone
    r1.step(t);
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(holders(r1).size(), 1u);
  EXPECT_EQ(state(r1, "p0"), ActionState::kActive);
}

// The auctioneer's side of the fence: a holding that is no longer confirmed (its coalition
// broke, or it was withdrawn) is not awarded again until the last lease granted on it has
// lapsed; a task never leased here is not fenced.
TEST_F(AuctionDdsTest, ATaskIsFencedUntilTheLastLeaseGrantedOnItLapses) {
  options.holder_lease = 2.0;
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  Auctioneer& a = auctioneer();
  DdsMarket& market = *markets.back();
  DdsTaskObserver observer(market);
  wait_for_robots(1);
  EXPECT_FALSE(market.fenced("t"));
  auto out = a.run(task("t"), 0.0);
  ASSERT_TRUE(out.ok() && out->winner.has_value());
  double t = 0.0;
  ASSERT_TRUE(test::wait_until(
      [&] {
        r1.step(t += 0.5);
        (void)observer.intact(*out->winner, t, 100.0);
        return market.fenced("t");
      },
      5s))
      << "the holder's reports are acknowledged";
  market.confirm_holding(*out->winner, false);  // the coalition broke
  const auto broke = std::chrono::steady_clock::now();
  ASSERT_TRUE(test::wait_until([&] {
    r1.step(t += 0.5);
    return !market.fenced("t");
  }, 5s));
  const double fenced_for = std::chrono::duration<double>(std::chrono::steady_clock::now() - broke).count();
  EXPECT_LE(fenced_for, options.holder_lease + 0.2);
  EXPECT_GE(fenced_for, options.holder_lease - 0.7) << "reports come twice a second: the last lease was granted at most 0.5 s before";
}

// A holder withdrawn while it is heard: once a report it sent after letting go says its lead is
// no longer active, the task is fenced no more (a coalition re-formed after a failed member is
// re-auctioned at once); the lease is what holds for a holder that says nothing.
TEST_F(AuctionDdsTest, AWithdrawnHolderThatReportsItLetGoFencesItsTaskNoLonger) {
  options.holder_lease = 2.0;
  RobotNode& r1 = quick_node("r1");
  Auctioneer& a = auctioneer();
  DdsMarket& market = *markets.back();
  DdsTaskObserver observer(market);
  wait_for_robots(1);
  auto out = a.run(TaskSpec{"t", "quick", {}}, 0.0);
  ASSERT_TRUE(out.ok() && out->winner.has_value());
  double t = 0.0;
  ASSERT_TRUE(test::wait_until(
      [&] {
        r1.step(t += 0.05);
        (void)observer.intact(*out->winner, t, 100.0);
        return !holders(r1).empty() && market.report("t", "r1").has_value();
      },
      5s));
  a.release("t", t);
  const auto withdrawn = std::chrono::steady_clock::now();
  EXPECT_TRUE(market.fenced("t")) << "right after the withdraw: the holder may not have heard it";
  ASSERT_TRUE(test::wait_until(
      [&] {
        r1.step(t += 0.05);
        return !market.fenced("t");
      },
      5s));
  EXPECT_TRUE(holders(r1).empty());
  EXPECT_LT(seconds_since(withdrawn), 1.5) << "lifted by the holder's report, not by the lease (2 s)";
}

// A holder that stops cleanly (its process told to end: a robot leaving the fleet) lets its
// task go and says so in a last report before its participant goes: the supervisor, hearing it
// gone, re-auctions at once instead of waiting out the lease.
TEST_F(AuctionDdsTest, AHolderThatStopsCleanlyLeavesItsTaskUnfenced) {
  options.holder_lease = 2.0;
  quick_node("r1");
  Auctioneer& a = auctioneer();
  DdsMarket& market = *markets.back();
  DdsTaskObserver observer(market);
  wait_for_robots(1);
  auto out = a.run(TaskSpec{"t", "quick", {}}, 0.0);
  ASSERT_TRUE(out.ok() && out->winner.has_value());
  double t = 0.0;
  ASSERT_TRUE(test::wait_until(
      [&] {
        nodes.back()->step(t += 0.05);
        (void)observer.intact(*out->winner, t, 100.0);
        return market.fenced("t") && market.report("t", "r1").has_value();
      },
      5s));
  nodes.clear();  // r1 stops
  ASSERT_TRUE(test::wait_until([&] { return market.live_robots().count("r1") == 0; }, 5s));
  const auto left = std::chrono::steady_clock::now();
  a.release("t", t);  // what the supervisor does when the holder leaves
  EXPECT_FALSE(market.fenced("t")) << "its last report said it let go";
  EXPECT_LT(seconds_since(left), 0.1);
}

// What a dispatcher waits for before its first auction (--expect): the robot's participant is
// matched both ways on every auction topic, not only present; never a robot nobody announced.
TEST_F(AuctionDdsTest, ARobotCountsAsMatchedOnceEveryAuctionTopicIsMatchedBothWays) {
  EXPECT_FALSE(plane->auction_matched("nobody"));
  auto r1 = std::make_unique<FakeRobot>("r1", domain, catalog.types());
  ASSERT_TRUE(test::wait_until([&] { return plane->auction_matched("r1"); }, 10s));
  for (std::size_t t = 0; t < kAuctionTopicCount; ++t) {
    EXPECT_GE(plane->auction_writers(static_cast<AuctionTopic>(t)), 2u) << topic_name(static_cast<AuctionTopic>(t));
    EXPECT_GE(plane->auction_readers(static_cast<AuctionTopic>(t)), 2u) << topic_name(static_cast<AuctionTopic>(t));
  }
  EXPECT_FALSE(plane->auction_matched("r2"));
  r1.reset();  // its participant goes: nothing of it is matched any more
  EXPECT_TRUE(test::wait_until([&] { return !plane->auction_matched("r1"); }, 10s));
}

// A simulation at --speed 4 whose clock has just started: the market has not measured its pace
// yet. A holder that says nothing is taken as stopped only after 2 s of wall clock, not after
// 2 s of mission time (0.5 s of wall clock: less than one repair of a lost discovery message),
// and no later than a few seconds.
TEST_F(AuctionDdsTest, AHolderIsSilentOnlyAfterTwoSecondsOfWallClockWhateverThePace) {
  FakeRobot quiet("quiet", domain, catalog.types());
  const auto start = std::chrono::steady_clock::now();
  auto mission = [start] { return 4.0 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  DdsMarket market(*plane, "auctioneer", nullptr, nullptr, mission, options);
  ASSERT_TRUE(test::wait_until([&] { return market.live_robots().count("quiet") == 1; }, 10s));
  DdsTaskObserver observer(market);
  const Bid holder{"t", "quiet", "p0", {"quiet/p0"}, 1.0, "r1", true};
  const auto watched = std::chrono::steady_clock::now();
  std::optional<double> broken_after;
  while (!broken_after && std::chrono::steady_clock::now() - watched < 6s) {
    if (!observer.intact(holder, mission(), 1.0).ok()) {
      broken_after = std::chrono::duration<double>(std::chrono::steady_clock::now() - watched).count();
    }
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(broken_after.has_value()) << "a holder that never reports is taken as stopped";
  EXPECT_GE(*broken_after, DdsMarket::kReportSilence);
  EXPECT_LT(*broken_after, DdsMarket::kReportSilence + 2.0);
}

TEST_F(AuctionDdsTest, OffersThatAreLateOrNeverTakenAreGivenBack) {
  options.hold_timeout = 0.5;
  RobotNode& producer = priced_node("producer", 100, {}, /*with_localize=*/true);
  RobotNode& consumer = priced_node("consumer", 100, {R"({"cost": 1})"});
  FakeRobot asker("asker", domain, catalog.types());
  wait_for_robots(3);
  // The fake sends raw messages: it waits itself until every participant's auction reader
  // (auctioneer, producer, consumer, its own) is matched, or the request could be lost.
  ASSERT_TRUE(asker.matched_with(4));
  // A request for a robot pose: the producer offers localize, held tentatively.
  RequestMessage req{"asker/q1", "asker", "", "t", 1, 0.5, "robot-pose", ""};
  ASSERT_TRUE(asker.plane->send_auction(req).ok());
  auto offered = [](const OfferMessage& o) { return o.offered; };
  ASSERT_TRUE(test::wait_until([&] { return asker.count<OfferMessage>(offered) == 1; }, 5s));
  EXPECT_EQ(holders(producer), std::vector<std::string>{"producer/localize"});
  // The asker never takes it nor says so (it died): the producer gives it back by itself.
  EXPECT_TRUE(test::wait_until([&] { return holders(producer).empty(); }, 5s)) << "expired after hold_timeout";

  // An offer that reaches a robot after its request closed is given back at once.
  OfferMessage late;
  late.recipient = "consumer";
  late.producer = "asker";
  late.request_id = "consumer/q12345";  // no such request open
  late.task_id = "t";
  late.offered = true;
  late.instance = "localize";
  ASSERT_TRUE(asker.plane->send_auction(late).ok());
  ASSERT_TRUE(test::wait_until([&] { return asker.count<ReleaseMessage>() == 1; }, 5s)) << "the late offer is released";
  EXPECT_EQ(consumer.market().stats().late_offers_released, 1u);
  // And a release reaches the producer's hold: a second request, then its release.
  req.request_id = "asker/q2";
  ASSERT_TRUE(asker.plane->send_auction(req).ok());
  ASSERT_TRUE(test::wait_until([&] { return asker.count<OfferMessage>(offered) == 2; }, 5s));
  ASSERT_TRUE(asker.plane->send_auction(ReleaseMessage{"producer", "asker", "t", "localize"}).ok());
  EXPECT_TRUE(test::wait_until([&] { return holders(producer).empty(); }, 2s));
}

TEST_F(AuctionDdsTest, ARobotLeavingMidRoundDoesNotKeepItOpen) {
  options.bid_window = 6.0;
  priced_node("r1", 100, {R"({"cost": 5})"});
  auto silent = std::make_unique<FakeRobot>("silent", domain, catalog.types());
  std::atomic<bool> announced{false};
  silent->respond = [&](const AuctionMessage& m) -> std::optional<AuctionMessage> {
    if (std::holds_alternative<AnnounceMessage>(m)) announced = true;
    return std::nullopt;  // never answers
  };
  Auctioneer& a = auctioneer();
  wait_for_robots(2);
  std::thread killer([&] {
    test::wait_until([&] { return announced.load(); }, 10s);
    silent.reset();  // its process goes mid-round
  });
  const auto start = std::chrono::steady_clock::now();
  auto out = a.run(task("t"), 0.0);
  const double took = seconds_since(start);
  killer.join();
  ASSERT_TRUE(out.ok());
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "r1");
  EXPECT_LT(took, options.bid_window) << "the round closes once the robots still there have answered";
}

// #17: a participant that announces a presence and never answers stretched every round to its
// window (9 ms became 1.5 s). After 3 rounds in a row closed without its answer it is no longer
// waited for, but in rounds spread ever wider (the 2nd, 4th, 8th, ... after); once it answers, it
// is waited for again.
TEST_F(AuctionDdsTest, ARobotThatNeverAnswersIsNoLongerWaitedForAfterThreeSilentRounds) {
  options.bid_window = 1.5;
  priced_node("r1", 100, {R"({"cost": 5, "mbps": 1})"});
  auto mute = std::make_unique<FakeRobot>("mute", domain, catalog.types());
  std::atomic<bool> speaks{false};
  mute->respond = [&](const AuctionMessage& message) -> std::optional<AuctionMessage> {
    const auto* m = std::get_if<AnnounceMessage>(&message);
    if (m == nullptr || !speaks) return std::nullopt;
    BidsMessage r{m->auctioneer, "mute", m->auction_id, m->round, {}};
    for (const auto& t : m->tasks) r.answers.push_back({t.task_id, BidsMessage::Answer::kRefusal, {}, 0.0, {}, true, "busy"});
    return r;
  };
  Auctioneer& a = auctioneer();
  wait_for_robots(2);
  std::vector<double> took;
  auto round = [&] {
    const auto start = std::chrono::steady_clock::now();
    auto out = a.run(task("t" + std::to_string(took.size())), 0.0);
    took.push_back(seconds_since(start));
    ASSERT_TRUE(out.ok()) << out.error().message();
  };
  for (int i = 0; i < 6; ++i) round();
  speaks = true;
  round();  // the 7th: mute is waited for (the 4th since it went silent) and answers
  speaks = false;
  round();  // the 8th: waited for again, from the start
  const auto text = [&] {
    std::string t;
    for (double s : took) t += " " + std::to_string(s);
    return t;
  };
  ASSERT_EQ(took.size(), 8u) << text();
  for (int i : {0, 1, 2, 4, 7}) EXPECT_GE(took[i], 1.4) << "round " << i + 1 << " waits its window for mute:" << text();
  for (int i : {3, 5, 6}) EXPECT_LT(took[i], 1.0) << "round " << i + 1 << " closes without mute:" << text();
}

TEST_F(AuctionDdsTest, TwoAuctioneersAnnouncingOneTaskIdDoNotDoubleBook) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5, "mbps": 60})", R"({"cost": 6, "mbps": 60})"});
  Auctioneer& a = auctioneer("alice");
  Auctioneer& b = auctioneer("bob");
  wait_for_robots(1);
  Result<AuctionOutcome> first = Error(ErrorCode::kInternal, "not run"), second = first;
  std::thread ta([&] { first = a.run(task("same"), 0.0); });
  std::thread tb([&] { second = b.run(task("same"), 0.0); });
  ta.join();
  tb.join();
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE(second.ok());
  const int won = first->winner.has_value() + second->winner.has_value();
  std::string all;
  for (const auto* o : {&*first, &*second}) {
    for (const auto& r : o->refusals) all += "\n  " + r;
  }
  EXPECT_EQ(won, 1) << "one robot holds a task id once:" << all;
  const auto& loser = first->winner ? *second : *first;
  bool said = false;
  for (const std::string& r : loser.refusals) said = said || r.find("already holds task same") != std::string::npos;
  EXPECT_TRUE(said) << "the second auctioneer is told why:" << all;
  EXPECT_TRUE(test::wait_until([&] { return holders(r1).size() == 1; }, 5s));
}

TEST_F(AuctionDdsTest, ManyTasksAnnouncedAtOnceAreAllocatedWithoutOverbooking) {
  std::vector<RobotNode*> robots = three_robots_for_six_tasks();
  Auctioneer& a = auctioneer();
  wait_for_robots(3);
  OverbookingWatch watch(robots);  // no resource over capacity at any instant
  constexpr int kTasks = 9;
  std::vector<Result<AuctionOutcome>> outs(kTasks, Error(ErrorCode::kInternal, "not run"));
  std::vector<std::thread> threads;
  for (int i = 0; i < kTasks; ++i) {
    threads.emplace_back([&, i] { outs[i] = a.run(task("t" + std::to_string(i)), 0.0); });
  }
  for (auto& t : threads) t.join();
  // Tasks that found every robot busy evaluating others are announced again, as a runner does.
  for (int round = 0; round < 5; ++round) {
    std::this_thread::sleep_for(200ms);  // the losers of the last rounds release what they held
    for (int i = 0; i < kTasks; ++i) {
      if (outs[i].ok() && !outs[i]->winner) outs[i] = a.run(task("t" + std::to_string(i)), 0.0);
    }
  }
  EXPECT_EQ(watch.stop(), 0);
  int won = 0;
  for (const auto& o : outs) {
    ASSERT_TRUE(o.ok());
    won += o->winner.has_value();
  }
  EXPECT_EQ(won, 6) << "two 40 Mb/s tasks fit on each of three 100 Mb/s robots";
  EXPECT_EQ(a.awarded().size(), 6u);
  for (RobotNode* r : robots) EXPECT_EQ(holders(*r).size(), 2u) << r->robot().id();
}

// Joint rounds over DDS: one announcement with every task, one answer per robot, one award.
TEST_F(AuctionDdsTest, AJointRoundAllocatesManyTasksWithoutOverbooking) {
  std::vector<RobotNode*> robots = three_robots_for_six_tasks();
  Auctioneer& a = auctioneer();
  wait_for_robots(3);
  OverbookingWatch watch(robots);  // no resource over capacity at any instant
  std::vector<TaskSpec> tasks;
  for (int i = 0; i < 9; ++i) tasks.push_back(task("t" + std::to_string(i)));
  auto out = a.run_rounds(tasks, 0.0, 5);
  ASSERT_TRUE(out.ok()) << out.error().message();
  const std::size_t won = out->allocated(), rounds = out->rounds;
  EXPECT_EQ(watch.stop(), 0);
  EXPECT_EQ(won, 6u) << "two 40 Mb/s tasks fit on each of three 100 Mb/s robots";
  EXPECT_EQ(a.awarded().size(), 6u);
  EXPECT_LE(rounds, 4u);
  EXPECT_GE(out->messages, 5u * rounds) << "per round: the announcement, three answers, the award";
  EXPECT_LE(out->messages, 9u * rounds) << "and at most three confirmations: one sample each, whatever the tasks";
  for (RobotNode* r : robots) {
    EXPECT_TRUE(test::wait_until([&] { return holders(*r).size() == 2u; }, 5s)) << r->robot().id();
  }
}

TEST_F(AuctionDdsTest, AJointRoundsAbsurdAnswersAreDroppedAndADeadWinnerHoldsNothing) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  auto ghost = std::make_unique<FakeRobot>("ghost", domain, catalog.types());
  ghost->respond = [](const AuctionMessage& message) -> std::optional<AuctionMessage> {
    const auto* m = std::get_if<AnnounceMessage>(&message);
    if (m == nullptr || m->round != RoundKind::kJoint || m->tasks.size() != 2) return std::nullopt;
    constexpr auto kBid = BidsMessage::Answer::kBid;
    BidsMessage r{m->auctioneer, {}, m->auction_id, RoundKind::kJoint, {}};
    BidsMessage::Entry nan_bid{m->tasks[0].task_id, kBid, "p0", std::nan(""), {"ghost/p0"}, true, {}};
    BidsMessage::Entry cheap{m->tasks[1].task_id, kBid, "p0", 0.1, {"ghost/p0"}, false, {}};
    BidsMessage::Entry stranger{"no-such-task", kBid, "p0", 0.0, {"ghost/p0"}, true, {}};
    r.answers = {nan_bid, stranger, cheap, cheap};  // the repeated entry counts once
    return r;  // and it never says it started
  };
  Auctioneer& a = auctioneer();
  wait_for_robots(2);
  auto outs = a.run_round({task("a"), task("b")}, 0.0);
  ASSERT_TRUE(outs.ok()) << outs.error().message();
  const AuctionOutcome& ta = (*outs)[0];
  const AuctionOutcome& tb = (*outs)[1];
  ASSERT_TRUE(ta.winner.has_value());
  EXPECT_EQ(ta.winner->bidder, "r1") << "a NaN cost is not a bid";
  bool invalid = false;
  for (const std::string& r : ta.refusals) invalid = invalid || r.find("ghost: invalid bid") != std::string::npos;
  EXPECT_TRUE(invalid);
  EXPECT_FALSE(tb.winner.has_value()) << "the ghost won b but never started it";
  bool said = false;
  for (const std::string& r : tb.refusals) said = said || r.find("did not start") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_EQ(tb.bids.size(), 2u) << "r1's alternative and the ghost's one bid";
  EXPECT_EQ(state(r1, "p0"), ActionState::kActive);
  EXPECT_TRUE(test::wait_until([&] { return holders(r1) == std::vector<std::string>{"r1/p0"}; }, 5s));
  EXPECT_EQ(a.awarded().size(), 1u);
  // b is announced again once the ghost is gone; r1 is busy with a, so nobody takes it, and
  // nothing is held for it.
  ghost.reset();
  ASSERT_TRUE(test::wait_until([&] { return plane->robots().size() == 1; }, 10s));
  auto retry = a.run_round({task("b"), task("c")}, 0.0);
  ASSERT_TRUE(retry.ok());
  EXPECT_FALSE((*retry)[0].winner.has_value());
  EXPECT_EQ(holders(r1), std::vector<std::string>{"r1/p0"});
}

// Issue #17's forgeries by a peer on the domain with no credentials, security off: each is
// dropped by the data plane (dataplane/provenance.hpp) and the real robots' work goes on.

// A bid of cost 0 under r1's name, from another participant, neither wins nor hides r1's own.
TEST_F(AuctionDdsTest, ABidInAnotherRobotsNameIsDroppedAndTheRealBidWins) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  FakeRobot evil("evil", domain, catalog.types());
  DataPlane* forger = evil.plane.get();
  evil.respond = on_announce([forger](const AnnounceMessage& m) {
    BidsMessage b = bid_for(m, 0.0, "r1");
    b.bidder = "r1";
    (void)forger->send_auction(b);
    return bid_for(m, 9.0, "evil");  // and an honest bid of its own
  });
  Auctioneer& a = auctioneer();
  wait_for_robots(2);
  auto out = a.run(task("t"), 0.0);
  ASSERT_TRUE(out.ok()) << out.error().message();
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "r1");
  EXPECT_DOUBLE_EQ(out->winner->cost, 5.0) << "r1's own bid, not the forged one";
  EXPECT_EQ(holders(r1), std::vector<std::string>{"r1/p0"});
}

// A made-up bidder with no presence is not heard: its cost-0 bid does not take the task.
TEST_F(AuctionDdsTest, ABidderNobodyAnnouncedIsNotHeard) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  FakeRobot ghost("ghost", domain, catalog.types(), /*present=*/false);
  ghost.respond = on_announce([](const AnnounceMessage& m) { return bid_for(m, 0.0, "ghost"); });
  FakeRobot slow("slow", domain, catalog.types());  // keeps the round open until the ghost's bid is in
  slow.delay_ms = 500;
  slow.respond = on_announce([](const AnnounceMessage& m) { return bid_for(m, 50.0, "slow"); });
  Auctioneer& a = auctioneer();
  wait_for_robots(2);
  ASSERT_TRUE(ghost.matched_with(3));
  auto out = a.run(task("t"), 0.0);
  ASSERT_TRUE(out.ok()) << out.error().message();
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "r1");
  EXPECT_EQ(holders(r1), std::vector<std::string>{"r1/p0"});
}

// A withdraw from a participant that announced and acknowledged nothing, or in a robot's name,
// leaves r1's running task alone; the auctioneer's own withdraw works. (One in the auctioneer's
// own name takes DDS Security to refuse: auctioneers have no presence to bind a name to.)
TEST_F(AuctionDdsTest, AWithdrawFromAnotherParticipantLeavesTheHolderAlone) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  FakeRobot evil("evil", domain, catalog.types());
  Auctioneer& a = auctioneer();
  wait_for_robots(2);
  auto out = a.run(task("t"), 0.0);
  ASSERT_TRUE(out.ok() && out->winner) << (out.ok() ? "no winner" : out.error().message());
  ASSERT_TRUE(evil.matched_with(2));
  ASSERT_TRUE(evil.plane->send_auction(WithdrawMessage{"t", "evil", ""}).ok());
  ASSERT_TRUE(evil.plane->send_auction(WithdrawMessage{"t", "evil", out->winner->round}).ok());
  ASSERT_TRUE(evil.plane->send_auction(WithdrawMessage{"t", "r1", ""}).ok());  // in a robot's name
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(holders(r1), std::vector<std::string>{"r1/p0"}) << "a forged withdraw released it";
  EXPECT_EQ(state(r1, "p0"), ActionState::kActive);
  a.release("t", 0.0);
  EXPECT_TRUE(test::wait_until([&] { return holders(r1).empty(); }, 5s)) << "the auctioneer's own withdraw";
}

// A second participant announcing the id r1 is refused while r1 is on the domain, and listed
// as a conflict; when r1 leaves, r1 is gone from the robots (the duplicate takes the name, as a
// restarted robot would).
TEST_F(AuctionDdsTest, ASecondPresenceOfARobotIdIsRefusedAndReported) {
  priced_node("r1", 100, {R"({"cost": 5})"});
  wait_for_robots(1);
  FakeRobot twin("r1", domain, catalog.types());
  ASSERT_TRUE(test::wait_until([&] { return !plane->presence_conflicts().empty(); }, 5s));
  const PresenceConflict c = plane->presence_conflicts().front();
  EXPECT_EQ(c.robot, "r1");
  EXPECT_NE(c.holder, c.refused);
  EXPECT_EQ(plane->robots().size(), 1u) << "one r1";
  nodes.clear();  // the real r1 leaves
  EXPECT_TRUE(test::wait_until([&] { return plane->presence_conflicts().empty(); }, 10s));
  EXPECT_EQ(plane->robots().size(), 1u) << "the other r1 took the name";
}

// An announcement that is never awarded (issue #17: one every 10 s kept r1's action reserved)
// holds r1's bid only for its window, as long again, and a second; not the 10 s hold timeout.
TEST_F(AuctionDdsTest, ARoundNeverAwardedLetsGoOfItsBidSoonAfterItsWindow) {
  RobotNode& r1 = priced_node("r1", 100, {R"({"cost": 5})"});
  FakeRobot teaser("teaser", domain, catalog.types());
  wait_for_robots(1);
  ASSERT_TRUE(teaser.matched_with(2));
  ASSERT_TRUE(test::wait_until([&] { return teaser.plane->auction_readers(AuctionTopic::kAnnounce) >= 2; }, 10s));
  bool held = false;
  for (int k = 1; k <= 5 && !held; ++k) {  // again if r1 was not listening yet
    AnnounceMessage a{"teaser/" + std::to_string(k), "teaser", RoundKind::kSingleTask, 0.3, {}, {{"t", "priced", "{}"}}};
    ASSERT_TRUE(teaser.plane->send_auction(a).ok());
    held = test::wait_until([&] { return !holders(r1).empty(); }, 1s);
  }
  ASSERT_TRUE(held) << "r1 bid and holds its action";
  const auto bid = std::chrono::steady_clock::now();
  ASSERT_TRUE(test::wait_until([&] { return holders(r1).empty(); }, 8s)) << "still held for a round never awarded";
  EXPECT_LT(seconds_since(bid), 4.0) << "held past its window";
}

}  // namespace
}  // namespace comutar
