// Robots composed from manifests with real plugins: admission over every resource (own,
// other robots', the environment), input chains, lifecycle, and misbehaving actions.
#include <gtest/gtest.h>

#include "robot/robot.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using test::compose;
using test::Directory;

class RobotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* p : {"comutar_read_laser", "comutar_localize", "comutar_detect_obstacle", "comutar_avoid_obstacle"}) {
      auto r = loader.load(test::plugin_file(p));
      ASSERT_TRUE(r.ok()) << r.error().message();
    }
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_demands")).ok());
    ASSERT_TRUE(loader.load(test::test_plugin_file("test_custom_kind")).ok());
  }
  Catalog catalog;
  PluginLoader loader{catalog};
  Directory dir;
};

const char* kLinkRobot = R"({
  "id": "r1",
  "resources": {"bandwidth": {"capacity": 100}, "cpu": {"capacity": 2}, "position": {}},
  "actions": [
    {"name": "a1", "action": "bandwidth_demand", "params": {"mbps": 10}},
    {"name": "a2", "action": "bandwidth_demand", "params": {"mbps": 40}},
    {"name": "a3", "action": "bandwidth_demand", "params": {"mbps": 30}},
    {"name": "a4", "action": "bandwidth_demand", "params": {"mbps": 30}},
    {"name": "neg", "action": "bandwidth_demand", "params": {"mbps": -5}},
    {"name": "nan", "action": "bandwidth_demand", "params": {"nan": true}},
    {"name": "ramp", "action": "ramp_demand", "params": {"slope": 10}},
    {"name": "box_a", "action": "region_demand", "params": {"x0": 0, "x1": 2}},
    {"name": "box_b", "action": "region_demand", "params": {"x0": 5, "x1": 6}},
    {"name": "thrower", "action": "throws_in_step", "params": {"good_steps": 2, "mbps": 5}},
    {"name": "lazy", "action": "fails_activate"},
    {"name": "liar", "action": "undeclared_constraint"},
    {"name": "forgetful", "action": "forgets_constraint"}
  ]
})";

TEST_F(RobotTest, PaperBandwidthExampleThroughRealPlugins) {
  auto r = compose(kLinkRobot, catalog, dir);
  ASSERT_TRUE(r);
  for (const char* a : {"a1", "a2", "a3"}) {
    auto ok = r->admit(a, 0);
    ASSERT_TRUE(ok.ok()) << ok.error().message();
  }
  Admission twin = r->can_admit("a4", 0);
  ASSERT_FALSE(twin.admitted());
  EXPECT_NE(twin.refusals[0].find("10 Mb/s [r1/a1] + 40 Mb/s [r1/a2] + 30 Mb/s [r1/a3] + 30 Mb/s [+r1/a4] = 110 Mb/s > 100 Mb/s"),
            std::string::npos)
      << twin.refusals[0];
  auto refused = r->admit("a4", 0);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code(), ErrorCode::kResourceExceeded);
  EXPECT_EQ(*r->state("a4"), ActionState::kIdle);
  ASSERT_TRUE(r->release("a2", 1).ok());
  EXPECT_TRUE(r->admit("a4", 1).ok()) << "fits once a2 let go";
}

TEST_F(RobotTest, AbsurdDemandsFromPluginsAreRefused) {
  auto r = compose(kLinkRobot, catalog, dir);
  EXPECT_FALSE(r->can_admit("neg", 0).admitted());
  EXPECT_FALSE(r->can_admit("nan", 0).admitted());
  Admission liar = r->can_admit("liar", 0);
  ASSERT_FALSE(liar.admitted());
  EXPECT_NE(liar.refusals[0].find("does not declare"), std::string::npos) << liar.refusals[0];
  EXPECT_EQ(r->ledger().demand_count(), 0u);
}

// A constraint the manifest declares and constraints() leaves out is refused at admission, named,
// rather than silently absent from the ledger.
TEST_F(RobotTest, DeclaredConstraintNotReturnedIsRefused) {
  auto r = compose(kLinkRobot, catalog, dir);
  Admission forgetful = r->can_admit("forgetful", 0);
  ASSERT_FALSE(forgetful.admitted());
  ASSERT_FALSE(forgetful.refusals.empty());
  EXPECT_NE(forgetful.refusals[0].find("r1/forgetful declared a constraint on position that constraints() did not "
                                       "return (returned: cpu, bandwidth)"),
            std::string::npos)
      << forgetful.refusals[0];
  auto admitted = r->admit("forgetful", 0);
  ASSERT_FALSE(admitted.ok());
  EXPECT_EQ(admitted.error().code(), ErrorCode::kPluginError);
  EXPECT_EQ(r->ledger().demand_count(), 0u) << "nothing of it is reserved";
  EXPECT_EQ(*r->state("forgetful"), ActionState::kIdle);
}

TEST_F(RobotTest, TimeVaryingConstraintIsEvaluatedAtAdmissionTime) {
  auto r = compose(kLinkRobot, catalog, dir);
  ASSERT_TRUE(r->admit("a2", 0).ok());                 // 40
  EXPECT_TRUE(r->can_admit("ramp", 5.0).admitted());   // 40 + 50
  EXPECT_FALSE(r->can_admit("ramp", 7.0).admitted());  // 40 + 70
}

TEST_F(RobotTest, PositionConstraintsOfConcurrentActionsMustIntersect) {
  auto r = compose(kLinkRobot, catalog, dir);
  ASSERT_TRUE(r->admit("box_a", 0).ok());
  Admission a = r->can_admit("box_b", 0);
  ASSERT_FALSE(a.admitted());
  EXPECT_NE(a.refusals[0].find("position@r1"), std::string::npos) << a.refusals[0];
}

TEST_F(RobotTest, CoordinationConstrainsAnotherRobotsResources) {
  auto gateway = compose(R"({"id": "gw", "resources": {"bandwidth": {"capacity": 50}, "position": {}},
                             "actions": [{"name": "own", "action": "bandwidth_demand", "params": {"mbps": 20}},
                                         {"name": "stay", "action": "region_demand", "params": {"x0": 10, "x1": 12}}]})",
                         catalog, dir);
  auto source = compose(R"({"id": "src", "resources": {"bandwidth": {"capacity": 100}},
                            "actions": [{"name": "relay", "action": "remote_bandwidth_demand",
                                         "params": {"gateway": "gw", "mbps": 25}},
                                        {"name": "big", "action": "remote_bandwidth_demand",
                                         "params": {"gateway": "gw", "mbps": 10}},
                                        {"name": "lost", "action": "remote_bandwidth_demand",
                                         "params": {"gateway": "nobody", "mbps": 1}}]})",
                        catalog, dir);
  ASSERT_TRUE(gateway && source);
  ASSERT_TRUE(gateway->admit("own", 0).ok());
  auto relay = source->admit("relay", 0);
  ASSERT_TRUE(relay.ok()) << relay.error().message();
  // The relay's demand lives in the gateway's ledger (Eq. 4: every robot's demand on gw's link).
  auto holders = gateway->ledger().holders();
  EXPECT_NE(std::find(holders.begin(), holders.end(), "src/relay"), holders.end());
  // 20 + 25 + 10 > 50 on gw's bandwidth: refused although src's own link is idle.
  Admission big = source->can_admit("big", 0);
  ASSERT_FALSE(big.admitted());
  EXPECT_NE(big.refusals[0].find("bandwidth@gw"), std::string::npos) << big.refusals[0];
  // The gateway itself can no longer go where the relay does not allow (x in [-1, 1]).
  Admission stay = gateway->can_admit("stay", 0);
  ASSERT_FALSE(stay.admitted());
  EXPECT_NE(stay.refusals[0].find("position@gw"), std::string::npos) << stay.refusals[0];
  Admission lost = source->can_admit("lost", 0);
  ASSERT_FALSE(lost.admitted());
  EXPECT_NE(lost.refusals[0].find("unknown robot 'nobody'"), std::string::npos);
  ASSERT_TRUE(source->release("relay", 1).ok());
  EXPECT_EQ(gateway->ledger().holders(), std::vector<std::string>{"gw/own"});
}

TEST_F(RobotTest, EnvironmentResourcesAreSharedByAllRobots) {
  auto spectrum = catalog.kinds().find("bandwidth");
  ASSERT_TRUE(dir.environment.add_resource("spectrum", spectrum, 30.0).ok());
  auto r1 = compose(R"({"id": "r1", "actions": [{"name": "e", "action": "environment_demand", "params": {"mbps": 20}}]})",
                    catalog, dir);
  auto r2 = compose(R"({"id": "r2", "actions": [{"name": "e", "action": "environment_demand", "params": {"mbps": 20}}]})",
                    catalog, dir);
  ASSERT_TRUE(r1->admit("e", 0).ok());
  Admission a = r2->can_admit("e", 0);
  ASSERT_FALSE(a.admitted());
  EXPECT_NE(a.refusals[0].find("spectrum@environment"), std::string::npos) << a.refusals[0];
}

TEST_F(RobotTest, PluginDefinedResourceKind) {
  auto r = compose(R"({"id": "r1", "resources": {"radio": {"kind": "radio-channels", "capacity": 2}},
                       "actions": [{"name": "c1", "action": "use_channel", "params": {"channel": 1}},
                                   {"name": "c1b", "action": "use_channel", "params": {"channel": 1}},
                                   {"name": "c6", "action": "use_channel", "params": {"channel": 6}},
                                   {"name": "c11", "action": "use_channel", "params": {"channel": 11}}]})",
                   catalog, dir);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->admit("c1", 0).ok());
  EXPECT_FALSE(r->can_admit("c1b", 0).admitted()) << "channel 1 is taken";
  ASSERT_TRUE(r->admit("c6", 0).ok());
  EXPECT_FALSE(r->can_admit("c11", 0).admitted()) << "the radio has two channels";
}

const char* kSensingRobot = R"({
  "id": "r1",
  "resources": {"bandwidth": {"capacity": 100}, "cpu": {"capacity": 1}, "energy": {"capacity": 20}, "position": {}},
  "actions": [
    {"name": "laser", "action": "read_laser", "params": {"rate_hz": 10, "beams": 8}},
    {"name": "detect", "action": "detect_obstacle", "params": {"min_points": 1}},
    {"name": "avoid", "action": "avoid_obstacle", "params": {"robot_radius": 0.2, "safety_margin": 0.1}},
    {"name": "follow", "action": "pose_consumer"},
    {"name": "loc", "action": "localize"}
  ]
})";

TEST_F(RobotTest, AdmittingAnActionAdmitsTheProducersOfItsInputs) {
  test::ScriptedRangeSensor laser;
  laser.next.range_min = 0.1F;
  laser.next.range_max = 8.0F;
  laser.next.angle_min = 0.0F;
  laser.next.angle_increment = 0.1F;
  laser.next.ranges = {2.0F, 2.0F, 9.0F, 9.0F, 9.0F, 9.0F, 9.0F, 9.0F};
  test::ScriptedOdometry odom;
  auto r = compose(kSensingRobot, catalog, dir, Devices{&laser, &odom, nullptr});
  ASSERT_TRUE(r);
  Admission a = r->can_admit("avoid", 0);
  EXPECT_TRUE(a.admitted());
  // cpu: laser 0.05 + detect 0.1 + avoid 0.05 in one check.
  EXPECT_TRUE(std::any_of(a.explanations.begin(), a.explanations.end(),
                          [](const std::string& l) { return l.find("= 0.2 cores ≤ 1 cores") != std::string::npos; }))
      << a.explanations.front();
  ASSERT_TRUE(r->activate("avoid", 0).ok());
  EXPECT_EQ(*r->state("laser"), ActionState::kActive);
  EXPECT_EQ(*r->state("detect"), ActionState::kActive);
  for (int i = 1; i <= 3; ++i) r->step(0.1 * i);
  auto obstacles = r->latest("detect", "obstacles");
  ASSERT_TRUE(obstacles.has_value());
  ASSERT_EQ(obstacles->get<Obstacles>()->obstacles.size(), 1u);
  // avoid_obstacle now keeps the robot out of a disc around (≈2, 0.1): φ_pos changed with the data.
  auto usage = r->ledger().usage(0.3);
  auto pos = std::find_if(usage.begin(), usage.end(), [](auto& u) { return u.resource == "position"; });
  const Region& region = std::get<Region>(pos->load);
  EXPECT_FALSE(region.contains(2.0, 0.1));
  EXPECT_TRUE(region.contains(0.0, 0.0));

  // Releasing the consumer releases the producers nobody else needs.
  ASSERT_TRUE(r->release("avoid", 1).ok());
  EXPECT_EQ(*r->state("laser"), ActionState::kIdle);
  EXPECT_EQ(*r->state("detect"), ActionState::kIdle);
  EXPECT_EQ(r->ledger().demand_count(), 0u);
}

// A producer that stops (a halted sensor) fails once it has been silent for stale_after; one that
// has produced nothing yet since it was activated (a feed across robots still being discovered,
// for seconds under packet loss) has the longer first-output grace.
TEST_F(RobotTest, ASilentProducerFailsAfterStaleAfterButItsFirstOutputHasLonger) {
  test::ScriptedRangeSensor laser;
  laser.halted = true;  // nothing from the start
  test::ScriptedOdometry odom;
  auto r = compose(kSensingRobot, catalog, dir, Devices{&laser, &odom, nullptr});
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->activate("laser", 0).ok());
  for (int i = 1; i <= 30; ++i) r->step(0.1 * i);
  EXPECT_FALSE(r->fail_if_silent("laser", 3.0, 1.0, 5.0).has_value()) << "3 s of silence from the start, grace 5 s";
  EXPECT_EQ(*r->state("laser"), ActionState::kActive);
  for (int i = 31; i <= 60; ++i) r->step(0.1 * i);
  auto why = r->fail_if_silent("laser", 6.0, 1.0, 5.0);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(*why, "nothing for 6.0 s");
  EXPECT_EQ(*r->state("laser"), ActionState::kFailed);

  test::ScriptedRangeSensor halting;
  halting.next.ranges = {2.0F};
  auto r2 = compose(kSensingRobot, catalog, dir, Devices{&halting, &odom, nullptr});
  ASSERT_TRUE(r2->activate("laser", 0).ok());
  for (int i = 1; i <= 10; ++i) r2->step(0.1 * i);
  halting.halted = true;
  for (int i = 11; i <= 25; ++i) r2->step(0.1 * i);
  auto halted = r2->fail_if_silent("laser", 2.5, 1.0, 5.0);
  ASSERT_TRUE(halted.has_value()) << "it had produced: 1.5 s of silence is past stale_after";
  EXPECT_EQ(*halted, "nothing for 1.5 s");
}

TEST_F(RobotTest, SharedProducerStaysWhileAnotherConsumerNeedsIt) {
  test::ScriptedRangeSensor laser;
  test::ScriptedOdometry odom;
  auto r = compose(kSensingRobot, catalog, dir, Devices{&laser, &odom, nullptr});
  ASSERT_TRUE(r->admit("laser", 0).ok());
  ASSERT_TRUE(r->admit("avoid", 0).ok());
  ASSERT_TRUE(r->release("avoid", 1).ok());
  EXPECT_EQ(*r->state("laser"), ActionState::kAdmitted) << "still requested on its own";
  EXPECT_EQ(*r->state("detect"), ActionState::kIdle);
}

TEST_F(RobotTest, MissingProducerIsAClearRefusal) {
  auto r = compose(R"({"id": "r1", "resources": {"cpu": {"capacity": 1}, "position": {}},
                       "actions": [{"name": "avoid", "action": "avoid_obstacle"}]})",
                   catalog, dir);
  Admission a = r->can_admit("avoid", 0);
  ASSERT_FALSE(a.admitted());
  EXPECT_NE(a.refusals[0].find("input 'obstacles' (obstacles) of 'avoid' has no producer on robot r1"), std::string::npos)
      << a.refusals[0];
}

TEST_F(RobotTest, ActivationNeedsTheDevicesAndRollsBack) {
  auto r = compose(kSensingRobot, catalog, dir);  // no devices at all
  Status s = r->activate("avoid", 0);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("has no range sensor"), std::string::npos) << s.message();
  for (const char* a : {"laser", "detect", "avoid"}) EXPECT_EQ(*r->state(a), ActionState::kIdle) << a;
  EXPECT_EQ(r->ledger().demand_count(), 0u) << "a failed activation keeps no reservation";
}

TEST_F(RobotTest, ActionThatThrowsInStepIsStoppedAndReleasedOthersGoOn) {
  test::ScriptedOdometry odom;
  auto r = compose(kLinkRobot, catalog, dir, Devices{nullptr, &odom, nullptr});
  ASSERT_TRUE(r->activate("a1", 0).ok());
  ASSERT_TRUE(r->activate("thrower", 0).ok());
  r->step(0.1);
  r->step(0.2);
  EXPECT_EQ(*r->state("thrower"), ActionState::kActive);
  r->step(0.3);
  EXPECT_EQ(*r->state("thrower"), ActionState::kFailed);
  EXPECT_NE(r->last_error("thrower").find("boom in step"), std::string::npos);
  EXPECT_EQ(*r->state("a1"), ActionState::kActive) << "the others keep running";
  EXPECT_EQ(r->ledger().holders(), std::vector<std::string>{"r1/a1"}) << "its resources are released";
  r->step(0.4);
  // A failed action can be admitted again.
  EXPECT_TRUE(r->admit("thrower", 0.5).ok());
}

TEST_F(RobotTest, FailedActivationReportsAndReleases) {
  auto r = compose(kLinkRobot, catalog, dir);
  Status s = r->activate("lazy", 0);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("device missing"), std::string::npos);
  EXPECT_EQ(r->ledger().demand_count(), 0u);
}

TEST_F(RobotTest, CompositionReportsEveryBadActionAtOnce) {
  auto r = Robot::compose(test::robot_manifest(R"({
    "id": "r1",
    "resources": {"bandwidth": {"capacity": 10}},
    "actions": [
      {"name": "x", "action": "throws_in_constructor"},
      {"name": "y", "action": "throws_in_configure"},
      {"name": "z", "action": "bandwidth_demand", "params": {"mbps": "lots"}},
      {"name": "w", "action": "no_such_action"}
    ]})"), catalog, dir);
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message();
  EXPECT_NE(m.find("/actions/2/params/mbps: expected a number"), std::string::npos) << m;
  EXPECT_NE(m.find("/actions/3/action"), std::string::npos) << m;
  auto r2 = Robot::compose(test::robot_manifest(R"({
    "id": "r1", "actions": [{"name": "x", "action": "throws_in_constructor"}, {"name": "y", "action": "throws_in_configure"}]})"),
                           catalog, dir);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message().find("/actions/0: constructor of action 'throws_in_constructor' threw: boom in constructor"),
            std::string::npos)
      << r2.error().message();
  EXPECT_NE(r2.error().message().find("/actions/1: y: configure threw: boom in configure"), std::string::npos)
      << r2.error().message();
}

TEST_F(RobotTest, MissingResourceForADeclaredConstraintFailsComposition) {
  auto r = Robot::compose(test::robot_manifest(R"({"id": "r1", "actions": [{"name": "laser", "action": "read_laser"}]})"),
                          catalog, dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("constrains resource 'bandwidth' (bandwidth) but robot 'r1' declares no such resource"),
            std::string::npos)
      << r.error().message();
}

}  // namespace
}  // namespace comutar
