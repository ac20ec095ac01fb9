// Action declarations: parameters with types and ranges, manifest consistency.
#include <gtest/gtest.h>

#include <cmath>

#include "comutar/action.hpp"
#include "comutar/types.hpp"

namespace comutar {
namespace {

TEST(ParamSpec, ChecksTypeAndRange) {
  auto speed = ParamSpec::number("max_speed", 1.0, 0.0, 2.0, "m/s", "");
  EXPECT_TRUE(speed.check(1.5).ok());
  EXPECT_TRUE(speed.check(std::int64_t{2}).ok()) << "an integer is a number";
  Status out = speed.check(3.1);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.message(), "3.1 outside [0, 2]");
  EXPECT_FALSE(speed.check(std::string("fast")).ok());
  EXPECT_FALSE(speed.check(std::nan("")).ok());

  auto beams = ParamSpec::integer("beams", 360, 1, 4096, "");
  EXPECT_TRUE(beams.check(std::int64_t{720}).ok());
  EXPECT_FALSE(beams.check(720.5).ok()) << "a fraction is not an integer";
  EXPECT_FALSE(beams.check(std::int64_t{0}).ok());

  EXPECT_TRUE(ParamSpec::flag("on", false, "").check(true).ok());
  EXPECT_FALSE(ParamSpec::flag("on", false, "").check(std::int64_t{1}).ok());
  EXPECT_TRUE(ParamSpec::text("gw", "", "").check(std::string("r2")).ok());
}

TEST(ActionManifest, CheckFindsInconsistentDeclarations) {
  ActionManifest m{.name = "a", .inputs = {{"in", "range-data", ""}, {"in", "robot-pose", ""}}};
  EXPECT_FALSE(m.check().ok());
  ActionManifest d{.name = "b", .params = {ParamSpec::number("x", 5.0, 0.0, 1.0, "", "")}};
  Status s = d.check();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("default of parameter 'x'"), std::string::npos);
  EXPECT_FALSE(ActionManifest{}.check().ok()) << "a manifest needs a name";
  ActionManifest ok{.name = "c", .outputs = {{"scan", "range-data", ""}}};
  EXPECT_TRUE(ok.check().ok());
  // An output's name is a token of its DDS topic (rt/<robot>/<instance>/<port>).
  ActionManifest dash{.name = "e", .outputs = {{"scan-data", "range-data", ""}}};
  Status bad = dash.check();
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("e: output port 'scan-data': '-' is not allowed in a ROS 2 name"), std::string::npos)
      << bad.message();
}

TEST(Parameters, TypedGettersRefuseUndeclaredNames) {
  Parameters p({{"rate", 10.0}, {"beams", std::int64_t{360}}, {"on", true}, {"gw", std::string("r2")}});
  EXPECT_DOUBLE_EQ(p.number("rate"), 10.0);
  EXPECT_DOUBLE_EQ(p.number("beams"), 360.0);
  EXPECT_EQ(p.integer("beams"), 360);
  EXPECT_TRUE(p.flag("on"));
  EXPECT_EQ(p.text("gw"), "r2");
  EXPECT_THROW((void)p.number("nope"), std::logic_error);
  EXPECT_THROW((void)p.integer("rate"), std::logic_error);
}

TEST(Sample, HoldsOneInformationType) {
  RobotPose pose;
  pose.pose.x = 3;
  Sample s = Sample::of(pose, 1.5);
  EXPECT_EQ(s.type(), "robot-pose");
  EXPECT_DOUBLE_EQ(s.stamp(), 1.5);
  ASSERT_NE(s.get<RobotPose>(), nullptr);
  EXPECT_DOUBLE_EQ(s.get<RobotPose>()->pose.x, 3);
  EXPECT_EQ(s.get<RangeData>(), nullptr);
  EXPECT_TRUE(Sample().empty());
}

TEST(InformationTypeRegistry, BuiltinsAreBoundToIdlTypes) {
  auto reg = InformationTypeRegistry::with_builtins();
  for (const char* t : {"range-data", "robot-pose", "box-pose", "obstacles"}) {
    const InformationType* it = reg.find(t);
    ASSERT_NE(it, nullptr) << t;
    EXPECT_EQ(it->idl_type.rfind("comutar::msg::dds_::", 0), 0u) << it->idl_type;
    EXPECT_GT(it->nominal_sample_bytes, 0u);
  }
  EXPECT_FALSE(reg.add({"range-data", "", "", 0}).ok());
  EXPECT_FALSE(reg.add({"*", "", "", 0}).ok());
}

}  // namespace
}  // namespace comutar
