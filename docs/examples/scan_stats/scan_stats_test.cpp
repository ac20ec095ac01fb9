// scan_stats tested as a plugin author tests an action, out of tree: no robot, no loader, only
// the installed SDK's testing header (comutar/testing.hpp): a fake context the test drives.
#include <gtest/gtest.h>

#include <comutar/testing.hpp>

#include "scan_stats.hpp"

namespace {

using namespace comutar;

RangeData scan_with_nearest(float nearest, double stamp) {
  RangeData d;
  d.stamp = stamp;
  d.range_min = 0.1F;
  d.range_max = 10.0F;
  d.ranges = {5.0F, nearest, 5.0F};
  return d;
}

TEST(ScanStats, CountsCloseCallsAndProgressesWithScans) {
  const ActionManifest m = scan_stats::ScanStats::manifest();
  ASSERT_TRUE(m.check().ok());
  auto params = testkit::parameters(m, {{"clearance", 0.5}, {"scans_wanted", std::int64_t{4}}});
  ASSERT_TRUE(params.ok()) << params.error().message();
  testkit::FakeContext ctx(m, *params, "inspector", "stats");
  scan_stats::ScanStats action;
  ASSERT_TRUE(action.configure(ctx).ok());
  ASSERT_TRUE(action.activate(ctx).ok());
  for (float nearest : {2.0F, 0.3F, 0.05F /* below range_min: no return */, 0.4F}) {
    ctx.t += 0.1;
    ctx.set_input_as("scan", scan_with_nearest(nearest, ctx.t));
    ASSERT_TRUE(action.step(ctx).ok());
  }
  EXPECT_EQ(action.close_calls(), 2);
  EXPECT_EQ(ctx.logs.size(), 2u);
  EXPECT_DOUBLE_EQ(action.progress(), 1.0);
  ASSERT_TRUE(action.step(ctx).ok());  // the same scan again: nothing new
  EXPECT_EQ(action.close_calls(), 2);
}

TEST(ScanStats, ReturnsItsDeclaredConstraintAndARangeCheckedParameterIsRefused) {
  const ActionManifest m = scan_stats::ScanStats::manifest();
  testkit::FakeContext ctx(m, *testkit::parameters(m, {{"cpu", 0.25}}));
  scan_stats::ScanStats action;
  ASSERT_TRUE(action.configure(ctx).ok());
  const auto phis = action.constraints(ctx);
  ASSERT_EQ(phis.size(), m.constraints.size());
  EXPECT_EQ(phis[0].target().resource, "cpu");
  EXPECT_DOUBLE_EQ(action.cost_estimate(TaskSpec{"t", "inspect-scans", ctx.params()}, ctx), 0.25);
  EXPECT_FALSE(testkit::parameters(m, {{"clearance", -1.0}}).ok());
}

}  // namespace
