// The auction (paper Alg. 1) on real robots composed from manifests, with real plugins, in
// process: the cheapest admissible bid wins and nobody else keeps a reservation; task parameters
// configure the bidders; absurd bids are refused; many tasks never overbook a resource; a busy
// robot multitasks when its constraints allow; a task whose winner needs another robot's data
// is allocated to the two-robot coalition (Fig. 4), which then runs.
#include <gtest/gtest.h>

#include <cmath>

#include "allocation/auction.hpp"
#include "comutar/sim/simulator.hpp"
#include "in_process_fleet.hpp"

namespace comutar {
namespace {

class AuctionTest : public ::testing::Test, public test::InProcessFleet {
 protected:
  void SetUp() override {
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_demands")).ok());
    for (const char* p : {"comutar_read_laser", "comutar_localize", "comutar_detect_box", "comutar_push_box",
                          "comutar_export_data", "comutar_import_data"}) {
      ASSERT_TRUE(loader.load(test::plugin_file(p)).ok()) << p;
    }
  }
  // A robot with `capacity` Mb/s and priced_task instances p0..p(n-1) given as JSON params.
  Robot& priced_robot(const std::string& id, double capacity, const std::vector<std::string>& params) {
    std::string json = R"({"id": ")" + id + R"(", "resources": {"bandwidth": {"capacity": )" + std::to_string(capacity) +
                       R"(}}, "actions": [)";
    for (std::size_t i = 0; i < params.size(); ++i) {
      json += (i ? ", " : "") + std::string(R"({"name": "p)") + std::to_string(i) + R"(", "action": "priced_task", "params": )" +
              params[i] + "}";
    }
    json += "]}";
    return add(test::compose(json, catalog, dir));
  }
  // Load and capacity of every scalar resource of every robot: nothing over capacity.
  void expect_within_capacity(Time t) {
    for (const auto& r : robots) {
      for (const ResourceUsage& u : r->ledger().usage(t)) {
        if (!std::holds_alternative<double>(u.capacity)) continue;
        EXPECT_LE(std::get<double>(u.load), std::get<double>(u.capacity) + 1e-9) << r->id() << "/" << u.resource;
      }
    }
  }
  static TaskSpec task(const std::string& id, const std::string& kind, Parameters params = {}) {
    return TaskSpec{id, kind, std::move(params)};
  }
  // Fig. 4's world: a 1 kg box at (1, 0), a watcher and a pusher beside it (null: it did not load).
  static std::unique_ptr<sim::Simulator> push_world() {
    auto world = sim::parse_world(R"({"bounds": [-5, 5, -5, 5],
      "boxes": [{"id": "big", "x": 1.0, "y": 0.0, "length": 0.6, "width": 1.2, "mass": 1}]})");
    if (!world.ok()) return nullptr;
    auto simulator = std::make_unique<sim::Simulator>(*world, 0.05, 1);
    if (!simulator->add_robot({"watcher", {0.0, -0.3, 0.0}}).ok() || !simulator->add_robot({"pusher", {0.0, 0.3, 0.0}}).ok()) {
      return nullptr;
    }
    return simulator;
  }
  static constexpr const char* kPushResources =
      R"("resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1}, "energy": {"capacity": 100}})";

};

TEST_F(AuctionTest, CheapestAdmissibleBidWinsAndLosersHoldNothing) {
  Robot& r1 = priced_robot("r1", 100, {R"({"cost": 5})"});
  Robot& r2 = priced_robot("r2", 100, {R"({"cost": 3})"});
  auto out = auctioneer.run(task("t1", "priced"), 0.0);
  ASSERT_TRUE(out.ok()) << out.error().message();
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "r2");
  EXPECT_DOUBLE_EQ(out->winner->cost, 3.0);
  EXPECT_EQ(out->bids.size(), 2u);
  EXPECT_EQ(*r2.state("p0"), ActionState::kActive);
  EXPECT_EQ(*r1.state("p0"), ActionState::kIdle);
  EXPECT_TRUE(r1.ledger().holders().empty()) << "the loser's tentative reservation is released";
  EXPECT_EQ(r2.ledger().holders(), std::vector<std::string>{"r2/p0"});
  EXPECT_GE(out->messages, 6u) << "announce to 2, 2 bids, award to 2";
  // Alg. 1's first test uses the task's parameters: 150 Mb/s fits neither robot.
  auto none = auctioneer.run(task("t2", "priced", Parameters({{"mbps", 150.0}})), 0.0);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->winner.has_value());
  ASSERT_EQ(none->refusals.size(), 2u);
  EXPECT_NE(none->refusals[0].find("bandwidth"), std::string::npos) << none->refusals[0];
}

TEST_F(AuctionTest, TaskParametersDecideWhoCanBid) {
  Robot& small = priced_robot("small", 50, {R"({"cost": 1})"});
  Robot& big = priced_robot("big", 200, {R"({"cost": 9})"});
  auto out = auctioneer.run(task("t", "priced", Parameters({{"mbps", 80.0}})), 0.0);
  ASSERT_TRUE(out.ok());
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "big") << "the cheaper robot cannot carry 80 Mb/s";
  EXPECT_EQ(*big.state("p0"), ActionState::kActive);
  EXPECT_EQ(*small.state("p0"), ActionState::kIdle);
  EXPECT_DOUBLE_EQ(std::get<double>(big.ledger().usage(0.0).front().load), 80.0) << "configured from the task";
}

TEST_F(AuctionTest, AbsurdBidsAreRefusedWithTheirReason) {
  priced_robot("nan", 100, {R"({"bid": "nan"})"});
  priced_robot("inf", 100, {R"({"bid": "infinity"})"});
  priced_robot("neg", 100, {R"({"cost": -4})"});
  priced_robot("throws", 100, {R"({"throws": true})"});
  Robot& sane = priced_robot("sane", 100, {R"({"cost": 7})"});
  auto out = auctioneer.run(task("t", "priced"), 0.0);
  ASSERT_TRUE(out.ok());
  ASSERT_TRUE(out->winner.has_value());
  EXPECT_EQ(out->winner->bidder, "sane");
  ASSERT_EQ(out->refusals.size(), 4u);
  for (const std::string& r : out->refusals) {
    const bool explained = r.find("must be finite and not negative") != std::string::npos || r.find("threw") != std::string::npos;
    EXPECT_TRUE(explained) << r;
  }
  for (const auto& r : robots) {
    if (r.get() != &sane) {
      EXPECT_TRUE(r->ledger().holders().empty()) << r->id() << " keeps nothing reserved";
    }
  }
}

TEST_F(AuctionTest, ATaskIdAllocatedTwiceIsRefused) {
  priced_robot("r1", 100, {R"({})", R"({})"});
  ASSERT_TRUE(auctioneer.run(task("same", "priced"), 0.0).ok());
  auto again = auctioneer.run(task("same", "priced"), 0.0);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().code(), ErrorCode::kAlreadyExists);
  EXPECT_EQ(*robots[0]->state("p1"), ActionState::kIdle) << "the second announcement reserved nothing";
}

TEST_F(AuctionTest, ManyTasksAreAllocatedWithoutOverbooking) {
  // Three robots of 100 Mb/s with four 30 Mb/s actions each: three fit on a robot at a time.
  for (const char* id : {"a", "b", "c"}) {
    priced_robot(id, 100, {R"({"mbps": 30, "cost": 1})", R"({"mbps": 30, "cost": 2})", R"({"mbps": 30, "cost": 3})",
                           R"({"mbps": 30, "cost": 4})"});
  }
  std::size_t allocated = 0;
  for (int i = 0; i < 12; ++i) {
    auto out = auctioneer.run(task("t" + std::to_string(i), "priced"), 0.0);
    ASSERT_TRUE(out.ok());
    allocated += out->winner ? 1 : 0;
    expect_within_capacity(0.0);
  }
  EXPECT_EQ(allocated, 9u) << "9 x 30 Mb/s fit, the 4th action of each robot never does";
  for (const auto& r : robots) EXPECT_EQ(r->ledger().holders().size(), 3u) << r->id();
  // Giving a task up frees its robot for the next one.
  const std::string owner = auctioneer.awarded().at("t0").bidder;
  auctioneer.release("t0", 1.0);
  auto next = auctioneer.run(task("t12", "priced"), 1.0);
  ASSERT_TRUE(next.ok());
  ASSERT_TRUE(next->winner.has_value());
  EXPECT_EQ(next->winner->bidder, owner);
  expect_within_capacity(1.0);
}

TEST_F(AuctionTest, ABusyRobotMultitasksWhenItsConstraintsStillIntersect) {
  Robot& r1 = priced_robot("r1", 100, {R"({"mbps": 40, "cost": 1})", R"({"mbps": 40, "cost": 1})", R"({"mbps": 40, "cost": 1})"});
  Robot& r2 = priced_robot("r2", 100, {R"({"mbps": 40, "cost": 5})"});
  ASSERT_EQ(auctioneer.run(task("a", "priced"), 0.0)->winner->bidder, "r1");
  ASSERT_EQ(auctioneer.run(task("b", "priced"), 0.0)->winner->bidder, "r1") << "80 of 100 Mb/s: r1 runs both";
  EXPECT_EQ(*r1.state("p0"), ActionState::kActive);
  EXPECT_EQ(*r1.state("p1"), ActionState::kActive);
  auto c = auctioneer.run(task("c", "priced"), 0.0);
  ASSERT_TRUE(c->winner.has_value());
  EXPECT_EQ(c->winner->bidder, "r2") << "a third 40 Mb/s task does not fit r1, which does not bid";
  EXPECT_EQ(*r1.state("p2"), ActionState::kIdle);
  EXPECT_EQ(*r2.state("p0"), ActionState::kActive);
}

TEST_F(AuctionTest, ARobotThatLeftIsNotAsked) {
  priced_robot("r1", 100, {R"({"cost": 5})"});
  Robot& r2 = priced_robot("r2", 100, {R"({"cost": 1})"});
  market.remove("r2");
  auto out = auctioneer.run(task("t", "priced"), 0.0);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->winner->bidder, "r1");
  EXPECT_TRUE(r2.ledger().holders().empty());
}

// Fig. 4: the pusher has no laser; its push_box needs a box-pose that only the other robot can
// produce (detect_box, exported in the map frame), which it imports into its own frame.
TEST_F(AuctionTest, ATaskNeedingAnotherRobotsDataIsAllocatedToTheCoalitionWhichRuns) {
  std::unique_ptr<sim::Simulator> world = push_world();
  ASSERT_TRUE(world);
  sim::Simulator& simulator = *world;
  const char* resources = kPushResources;
  Robot& watcher = add(test::compose(std::string(R"({"id": "watcher", )") + resources + R"(,
    "actions": [{"name": "laser", "action": "read_laser"}, {"name": "localize", "action": "localize"},
                {"name": "detect", "action": "detect_box"}, {"name": "export", "action": "export_data"}]})",
                                     catalog, dir, simulator.devices("watcher")));
  Robot& pusher = add(test::compose(std::string(R"({"id": "pusher", )") + resources + R"(,
    "actions": [{"name": "localize", "action": "localize"}, {"name": "import", "action": "import_data"},
                {"name": "push", "action": "push_box"}]})",
                                    catalog, dir, simulator.devices("pusher")));
  auto out = auctioneer.run(task("push", "push-box", Parameters({{"goal_x", 3.0}})), 0.0);
  ASSERT_TRUE(out.ok());
  ASSERT_TRUE(out->winner.has_value()) << (out->refusals.empty() ? "" : out->refusals[0]);
  EXPECT_EQ(out->winner->bidder, "pusher");
  std::vector<std::string> coalition = out->winner->coalition;
  std::sort(coalition.begin(), coalition.end());
  EXPECT_EQ(coalition, (std::vector<std::string>{"pusher/import", "pusher/localize", "pusher/push", "watcher/detect",
                                                 "watcher/export", "watcher/laser", "watcher/localize"}));
  EXPECT_GT(out->messages, 6u) << "the coalition request and its answer count too";
  EXPECT_EQ(*watcher.state("export"), ActionState::kActive);
  EXPECT_EQ(*pusher.state("push"), ActionState::kActive);
  for (int i = 0; i < 6; ++i) {
    simulator.step();
    watcher.step(simulator.time());
    pusher.step(simulator.time());
  }
  auto imported = pusher.latest("import", "data");
  ASSERT_TRUE(imported.has_value()) << "the watcher's box reached the pusher";
  ASSERT_NE(imported->get<BoxPose>(), nullptr);
  EXPECT_NEAR(imported->get<BoxPose>()->pose.x, 1.0, 0.03);
  // Giving the task up releases the coalition on both robots.
  auctioneer.release("push", 1.0);
  EXPECT_TRUE(watcher.ledger().holders().empty());
  EXPECT_TRUE(pusher.ledger().holders().empty());
  EXPECT_EQ(*watcher.state("export"), ActionState::kIdle);
}

// Data in a robot's own frame crosses robots only through an action that says where it takes it
// from (import_data takes export_data's, in the map frame): a pusher whose importer is out (it
// failed, or another round holds it) does not push with the watcher's box pose fed straight
// in, in the watcher's odometry frame (detect_box, or the watcher's own importer), nor with its
// exported map-frame one. Seen under 30 % packet loss (loss_fig4_30): the blind robot's push_box
// took the box pose from the other robot's import_data, and both stood still.
TEST_F(AuctionTest, ARobotsFrameBoundInputIsNotFedFromAnotherRobotExceptThroughItsImporter) {
  std::unique_ptr<sim::Simulator> world = push_world();
  ASSERT_TRUE(world);
  sim::Simulator& simulator = *world;
  const char* resources = kPushResources;
  add(test::compose(std::string(R"({"id": "watcher", )") + resources + R"(,
    "actions": [{"name": "laser", "action": "read_laser"}, {"name": "localize", "action": "localize"},
                {"name": "detect", "action": "detect_box"}, {"name": "export", "action": "export_data"},
                {"name": "import", "action": "import_data"}]})",
                    catalog, dir, simulator.devices("watcher")));
  Robot& pusher = add(test::compose(std::string(R"({"id": "pusher", )") + resources + R"(,
    "actions": [{"name": "localize", "action": "localize"}, {"name": "import", "action": "import_data"},
                {"name": "push", "action": "push_box"}]})",
                                    catalog, dir, simulator.devices("pusher")));
  ASSERT_TRUE(pusher.fail("import", "out for this test", 0.0).ok());
  auto out = auctioneer.run(task("push", "push-box", Parameters({{"goal_x", 3.0}})), 0.0);
  ASSERT_TRUE(out.ok());
  ASSERT_FALSE(out->winner.has_value()) << "pushed with " << [&] {
    std::string c;
    for (const auto& m : out->winner->coalition) c += m + " ";
    return c;
  }();
  bool said = false;
  for (const auto& r : out->refusals) said = said || r.find("in its robot's frame") != std::string::npos;
  EXPECT_TRUE(said) << (out->refusals.empty() ? "no refusal" : out->refusals[0]);
  EXPECT_TRUE(pusher.ledger().holders().empty());
  // Its importer back, the pusher takes the watcher's box through it (Fig. 4).
  ASSERT_TRUE(pusher.recover("import").ok());
  auto again = auctioneer.run(task("push2", "push-box", Parameters({{"goal_x", 3.0}})), 0.0);
  ASSERT_TRUE(again.ok());
  ASSERT_TRUE(again->winner.has_value()) << (again->refusals.empty() ? "" : again->refusals[0]);
  const auto& members = again->winner->coalition;
  EXPECT_NE(std::find(members.begin(), members.end(), "pusher/import"), members.end());
  EXPECT_NE(std::find(members.begin(), members.end(), "watcher/export"), members.end());
  EXPECT_EQ(std::find(members.begin(), members.end(), "watcher/import"), members.end());
}

TEST_F(AuctionTest, NoCoalitionWhenNobodyProducesTheMissingInput) {
  const char* resources = R"("resources": {"bandwidth": {"capacity": 10}, "cpu": {"capacity": 1}, "energy": {"capacity": 100}})";
  test::ScriptedOdometry odom;
  Robot& pusher = add(test::compose(std::string(R"({"id": "pusher", )") + resources + R"(,
    "actions": [{"name": "localize", "action": "localize"}, {"name": "import", "action": "import_data"},
                {"name": "push", "action": "push_box"}]})",
                                    catalog, dir, Devices{nullptr, &odom, nullptr}));
  priced_robot("other", 100, {R"({})"});
  auto out = auctioneer.run(task("push", "push-box"), 0.0);
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE(out->winner.has_value());
  ASSERT_FALSE(out->refusals.empty());
  EXPECT_NE(out->refusals[0].find("no robot produces box-pose"), std::string::npos) << out->refusals[0];
  EXPECT_TRUE(pusher.ledger().holders().empty());
}

// Joint rounds: several tasks announced together, one answer per robot, one award.
TEST_F(AuctionTest, AJointRoundGivesEachRobotsActionOneTaskAndAlternativesWin) {
  Robot& r1 = priced_robot("r1", 100, {R"({"cost": 1})"});
  Robot& r2 = priced_robot("r2", 100, {R"({"cost": 2})"});
  auto outs = auctioneer.run_round({task("a", "priced"), task("b", "priced")}, 0.0);
  ASSERT_TRUE(outs.ok()) << outs.error().message();
  ASSERT_EQ(outs->size(), 2u);
  ASSERT_TRUE((*outs)[0].winner.has_value());
  ASSERT_TRUE((*outs)[1].winner.has_value()) << "r2's alternative for b wins: one round allocates both";
  EXPECT_EQ((*outs)[0].winner->bidder, "r1");
  EXPECT_TRUE((*outs)[0].winner->held);
  EXPECT_EQ((*outs)[1].winner->bidder, "r2");
  EXPECT_FALSE((*outs)[1].winner->held) << "r2 held a (its cheapest) and quoted b";
  EXPECT_EQ((*outs)[0].bids.size(), 2u);
  EXPECT_EQ((*outs)[1].bids.size(), 2u);
  EXPECT_EQ((*outs)[0].messages, 6u) << "one announcement to 2, 2 answers, one award to 2";
  EXPECT_EQ(*r1.state("p0"), ActionState::kActive);
  EXPECT_EQ(*r2.state("p0"), ActionState::kActive);
  EXPECT_EQ(r1.ledger().holders(), std::vector<std::string>{"r1/p0"});
  EXPECT_EQ(r2.ledger().holders(), std::vector<std::string>{"r2/p0"}) << "a, which r2 held, was released";
  ASSERT_EQ(participants[1]->running().size(), 1u);
  EXPECT_EQ(participants[1]->running()[0].task.id, "b");
  EXPECT_EQ(participants[1]->running()[0].lead, "p0");
  EXPECT_EQ(auctioneer.awarded().size(), 2u);
  // Given up, the alternative's task releases like any other.
  auctioneer.release("b", 1.0);
  EXPECT_TRUE(r2.ledger().holders().empty());
}

TEST_F(AuctionTest, AJointRoundOfManyTasksNeverOverbooks) {
  // Three robots of 100 Mb/s with three 40 Mb/s actions each: two fit on a robot at a time.
  for (const char* id : {"a", "b", "c"}) {
    priced_robot(id, 100, {R"({"mbps": 40, "cost": 1})", R"({"mbps": 40, "cost": 2})", R"({"mbps": 40, "cost": 3})"});
  }
  std::vector<TaskSpec> tasks;
  for (int i = 0; i < 9; ++i) tasks.push_back(task("t" + std::to_string(i), "priced"));
  auto first = auctioneer.run_round(tasks, 0.0);
  ASSERT_TRUE(first.ok());
  expect_within_capacity(0.0);
  std::vector<TaskSpec> left;
  std::size_t won = 0;
  for (std::size_t i = 0; i < first->size(); ++i) {
    if ((*first)[i].winner) {
      ++won;
    } else {
      left.push_back(tasks[i]);
    }
  }
  EXPECT_GE(won, 3u) << "every robot takes a task in the first round";
  // Rounds of what is left, as a runner does, until a round allocates nothing.
  auto rest = auctioneer.run_rounds(left, 0.0, 5);
  ASSERT_TRUE(rest.ok());
  expect_within_capacity(0.0);
  won += rest->allocated();
  const std::size_t rounds = 1 + rest->rounds;
  EXPECT_EQ(won, 6u) << "two 40 Mb/s tasks fit on each of three 100 Mb/s robots";
  EXPECT_LE(rounds, 4u);
  for (const auto& r : robots) EXPECT_EQ(r->ledger().holders().size(), 2u) << r->id();
}

TEST_F(AuctionTest, AJointRoundWithARepeatedOrAllocatedTaskIsRefusedWhole) {
  Robot& r1 = priced_robot("r1", 100, {R"({})", R"({})"});
  auto twice = auctioneer.run_round({task("x", "priced"), task("x", "priced")}, 0.0);
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(twice.error().message().find("appears twice"), std::string::npos);
  ASSERT_TRUE(auctioneer.run(task("held", "priced"), 0.0).ok());
  auto again = auctioneer.run_round({task("new", "priced"), task("held", "priced")}, 0.0);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().code(), ErrorCode::kAlreadyExists);
  EXPECT_EQ(r1.ledger().holders().size(), 1u) << "the refused rounds reserved nothing";
  auto empty_id = auctioneer.run_round({task("", "priced"), task("y", "priced")}, 0.0);
  EXPECT_FALSE(empty_id.ok());
}

TEST_F(AuctionTest, AJointRoundsAbsurdCostsAreNotBids) {
  priced_robot("nan", 100, {R"({"bid": "nan"})"});
  priced_robot("neg", 100, {R"({"cost": -4})"});
  priced_robot("throws", 100, {R"({"throws": true})"});
  Robot& sane = priced_robot("sane", 100, {R"({"cost": 7})"});
  auto outs = auctioneer.run_round({task("a", "priced"), task("b", "priced")}, 0.0);
  ASSERT_TRUE(outs.ok());
  ASSERT_TRUE((*outs)[0].winner.has_value());
  EXPECT_EQ((*outs)[0].winner->bidder, "sane");
  EXPECT_FALSE((*outs)[1].winner.has_value()) << "sane's one action takes one task of the round";
  EXPECT_EQ((*outs)[1].bids.size(), 1u) << "sane's alternative for b, which lost to its own bid for a";
  for (const auto& o : *outs) {
    EXPECT_EQ(o.refusals.size(), 3u) << o.task_id;
    for (const std::string& r : o.refusals) {
      const bool explained = r.find("must be finite and not negative") != std::string::npos ||
                             r.find("threw") != std::string::npos || r.find("sane") != std::string::npos;
      EXPECT_TRUE(explained) << r;
    }
  }
  for (const auto& r : robots) {
    if (r.get() != &sane) {
      EXPECT_TRUE(r->ledger().holders().empty()) << r->id() << " keeps nothing reserved";
    }
  }
}

// Bad awards of a joint round: an alternative this robot never quoted, and an action awarded two
// tasks at once. Neither starts anything unexpected, and what did not start is reported.
TEST_F(AuctionTest, AJointAwardThatCannotBeKeptReportsWhatDidNotStart) {
  Robot& r1 = priced_robot("r1", 100, {R"({"cost": 1})"});
  AuctionParticipant& p = *participants[0];
  auto answers = p.bid_round({task("a", "priced"), task("b", "priced")}, market, 0.0, "rnd");
  ASSERT_EQ(answers.size(), 2u);
  ASSERT_TRUE(answers[0].bid.has_value());
  ASSERT_TRUE(answers[1].bid.has_value());
  EXPECT_TRUE(answers[0].bid->held);
  EXPECT_FALSE(answers[1].bid->held) << "p0 is held for a; b gets an alternative";
  EXPECT_EQ(answers[1].bid->instance, "p0");
  Bid forged{"c", "r1", "p0", {"r1/p0"}, 1.0, "rnd", false};
  auto failed = p.settle_round({{"a", answers[0].bid}, {"b", answers[1].bid}, {"c", forged}}, 0.0, "rnd");
  EXPECT_EQ(failed.count("a"), 0u) << "a started";
  ASSERT_EQ(failed.count("b"), 1u) << "p0 already runs a";
  EXPECT_EQ(failed["b"], std::vector<std::string>{"r1/p0"});
  ASSERT_EQ(failed.count("c"), 1u) << "c was never quoted here";
  EXPECT_EQ(*r1.state("p0"), ActionState::kActive);
  ASSERT_EQ(p.running().size(), 1u);
  EXPECT_EQ(p.running()[0].task.id, "a");
  EXPECT_EQ(r1.ledger().holders(), std::vector<std::string>{"r1/p0"});
}

// Single-task rounds announced together (over DDS, one batch of announcements): an action held
// for one of them answers another with its quote, made while it was idle; the alternative holds
// nothing, starts only if the action is free when it wins, and a round's award forgets it.
TEST_F(AuctionTest, ASingleTaskAlternativeHoldsNothingAndStartsOnlyIfItsActionIsFree) {
  Robot& r1 = priced_robot("r1", 100, {R"({"cost": 1})"});
  AuctionParticipant& p = *participants[0];
  const auto qa = p.quote(task("a", "priced"), 0.0), qb = p.quote(task("b", "priced"), 0.0);
  ASSERT_TRUE(qa && qb);
  EXPECT_FALSE(qb->held);
  EXPECT_TRUE(r1.ledger().holders().empty()) << "a quote holds nothing";
  auto a = p.bid_or_alternative(task("a", "priced"), market, 0.0, "ra", qa);
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_TRUE(a->held) << "p0 was idle: a real bid";
  auto b = p.bid_or_alternative(task("b", "priced"), market, 0.0, "rb", qb);
  ASSERT_TRUE(b.ok()) << b.error().message();
  EXPECT_FALSE(b->held) << "p0 is held for a: b gets the quote";
  EXPECT_EQ(b->round, "rb");
  EXPECT_TRUE(p.held_tentatively("p0"));
  auto none = p.bid_or_alternative(task("c", "priced"), market, 0.0, "rc", std::nullopt);
  EXPECT_FALSE(none.ok()) << "no quote: the refusal says why";
  // b wins while a is undecided: p0 cannot start it.
  EXPECT_EQ(p.take_alternative("b", *b, 0.0, "rb"), std::vector<std::string>{"r1/p0"});
  EXPECT_EQ(*r1.state("p0"), ActionState::kAdmitted) << "still held for a";
  // Quoted again, a goes to another robot, and b's alternative then starts.
  auto b2 = p.bid_or_alternative(task("b", "priced"), market, 0.0, "rb2", qb);
  ASSERT_TRUE(b2.ok() && !b2->held);
  EXPECT_TRUE(p.settle("a", std::nullopt, 0.0, "ra").empty());
  EXPECT_FALSE(p.held_tentatively("p0"));
  EXPECT_TRUE(p.take_alternative("b", *b2, 0.0, "rb2").empty());
  EXPECT_EQ(*r1.state("p0"), ActionState::kActive);
  ASSERT_EQ(p.running().size(), 1u);
  EXPECT_EQ(p.running()[0].task.id, "b");
  // Taken once: the same award again, or one of a round never quoted, starts nothing.
  EXPECT_EQ(p.take_alternative("b", *b2, 0.0, "rb2"), std::vector<std::string>{"r1/p0"});
  Bid forged{"d", "r1", "p0", {"r1/p0"}, 1.0, "rd", false};
  EXPECT_EQ(p.take_alternative("d", forged, 0.0, "rd"), std::vector<std::string>{"r1/p0"});
  EXPECT_EQ(p.running().size(), 1u);
}

// The auctioneer of a single task prefers a bid that holds its coalition to a cheaper
// alternative, and awards an alternative only when no bid holds one.
TEST(SingleAward, AHeldBidBeatsACheaperAlternative) {
  Bid held{"t", "r2", "p0", {"r2/p0"}, 5.0, "x", true};
  Bid alternative{"t", "r1", "p0", {"r1/p0"}, 1.0, "x", false};
  EXPECT_EQ(single_award({alternative, held})->bidder, "r2");
  Bid other{"t", "r3", "p0", {"r3/p0"}, 0.5, "x", false};
  EXPECT_EQ(single_award({alternative, other})->bidder, "r3") << "the cheapest alternative";
  EXPECT_FALSE(single_award({}).has_value());
}

TEST_F(AuctionTest, AJointRoundNamingATaskTwiceIsAnsweredOnce) {
  Robot& r1 = priced_robot("r1", 100, {R"({"cost": 1})", R"({"cost": 2})"});
  auto answers = participants[0]->bid_round({task("a", "priced"), task("a", "priced")}, market, 0.0, "rnd");
  ASSERT_EQ(answers.size(), 2u);
  EXPECT_TRUE(answers[0].bid.has_value());
  EXPECT_FALSE(answers[1].bid.has_value());
  EXPECT_NE(answers[1].why.find("appears twice"), std::string::npos) << answers[1].why;
  EXPECT_EQ(r1.ledger().holders(), std::vector<std::string>{"r1/p0"}) << "one hold, for the first";
  (void)participants[0]->settle_round({{"a", std::nullopt}}, 0.0, "rnd");
  EXPECT_TRUE(r1.ledger().holders().empty());
}

TEST(JointAward, CheapestFirstAndOneTaskPerAction) {
  auto bid = [](std::string task, std::string robot, std::string inst, double cost) {
    return Bid{std::move(task), std::move(robot), std::move(inst), {}, cost, "r", true};
  };
  // r1 is cheapest for both; its one action takes t0 (cheaper), r2 takes t1.
  auto w = joint_award({{bid("t0", "r1", "x", 1.0), bid("t0", "r2", "x", 5.0)},
                        {bid("t1", "r1", "x", 2.0), bid("t1", "r2", "x", 3.0)}});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0]->bidder, "r1");
  EXPECT_EQ(w[1]->bidder, "r2");
  // Two actions of one robot may win two tasks; ties go to the lower robot id, then the earlier task.
  w = joint_award({{bid("t0", "r2", "x", 1.0), bid("t0", "r1", "x", 1.0)}, {bid("t1", "r1", "y", 1.0)}, {}});
  EXPECT_EQ(w[0]->bidder, "r1");
  EXPECT_EQ(w[0]->instance, "x");
  EXPECT_EQ(w[1]->bidder, "r1");
  EXPECT_EQ(w[1]->instance, "y");
  EXPECT_FALSE(w[2].has_value()) << "a task nobody bid for";
}

}  // namespace
}  // namespace comutar
