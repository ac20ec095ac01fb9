// Resource kinds: the codomains, ⊕, ≺ and φ_max of paper Table I.
#include <gtest/gtest.h>

#include <cmath>

#include "comutar/resource.hpp"

namespace comutar {
namespace {

TEST(ScalarKind, ComposesBySumAndFitsByLessOrEqual) {
  ScalarResourceKind bw("bandwidth", "Mb/s", "R+");
  ResourceValue total = bw.compose(bw.compose(10.0, 40.0), 30.0);
  EXPECT_DOUBLE_EQ(std::get<double>(total), 80.0);
  EXPECT_TRUE(bw.fits(total, 100.0));
  EXPECT_TRUE(bw.fits(100.0, 100.0));
  EXPECT_FALSE(bw.fits(100.5, 100.0));
  EXPECT_TRUE(bw.fits(bw.compose(0.1, 0.2), 0.3)) << "rounding must not refuse an exact fit";
  EXPECT_DOUBLE_EQ(std::get<double>(bw.identity()), 0.0);
}

TEST(ScalarKind, RejectsBadCapacitiesAndDemands) {
  ScalarResourceKind cpu("cpu", "cores", "R+");
  EXPECT_FALSE(cpu.capacity_from(-1.0).ok());
  EXPECT_FALSE(cpu.capacity_from(std::nan("")).ok());
  EXPECT_FALSE(cpu.capacity_from(INFINITY).ok());
  EXPECT_FALSE(cpu.capacity_from(std::nullopt).ok());
  EXPECT_TRUE(cpu.capacity_from(2.0).ok());
  EXPECT_FALSE(cpu.check_value(-0.5).ok());
  EXPECT_FALSE(cpu.check_value(std::nan("")).ok());
  EXPECT_FALSE(cpu.check_value(Region::everywhere()).ok());
  EXPECT_TRUE(cpu.check_value(0.5).ok());
  EXPECT_EQ(cpu.describe(1.5), "1.5 cores");
}

TEST(Region, IntersectsBoxesAndKeepsOutDiscs) {
  Region a = Region::box(0, 4, 0, 4);
  Region b = Region::box(2, 6, 2, 6);
  Region ab = a.intersect(b);
  ASSERT_TRUE(ab.bounds().has_value());
  EXPECT_DOUBLE_EQ(ab.bounds()->x0, 2);
  EXPECT_DOUBLE_EQ(ab.bounds()->x1, 4);
  EXPECT_FALSE(ab.empty());
  EXPECT_TRUE(ab.contains(3, 3));
  EXPECT_FALSE(ab.contains(1, 1));

  EXPECT_TRUE(Region::box(0, 1, 0, 1).intersect(Region::box(2, 3, 2, 3)).empty());
  EXPECT_TRUE(Region::nowhere().empty());
  EXPECT_FALSE(Region::everywhere().empty());

  Region hole = Region::everywhere();
  hole.keep_out({0, 0, 1.0});
  EXPECT_FALSE(hole.contains(0.5, 0));
  EXPECT_TRUE(hole.contains(1.5, 0));
  EXPECT_FALSE(hole.empty()) << "the plane minus a disc is not empty";
  Region covered = Region::box(-0.5, 0.5, -0.5, 0.5).intersect(hole);
  EXPECT_TRUE(covered.empty()) << "a box entirely inside a keep-out disc leaves nothing";
  Region partly = Region::box(0, 2, -0.5, 0.5).intersect(hole);
  EXPECT_FALSE(partly.empty());
}

TEST(Region, ClearanceIsHowFarAPointIsFromLeaving) {
  Region r = Region::box(0, 10, 0, 4);
  r.keep_out({5, 2, 1});
  EXPECT_DOUBLE_EQ(r.clearance(2, 2), 2.0) << "2 from the box's sides, 3 - 1 from the disc";
  EXPECT_DOUBLE_EQ(r.clearance(0.5, 2), 0.5);
  EXPECT_DOUBLE_EQ(r.clearance(5, 3.5), 0.5) << "the disc's edge and the box's top, both 0.5 away";
  EXPECT_DOUBLE_EQ(r.clearance(5, 2), 0.0) << "inside the keep-out disc";
  EXPECT_DOUBLE_EQ(r.clearance(-1, 2), 0.0) << "outside the box";
  EXPECT_TRUE(std::isinf(Region::everywhere().clearance(3, 4)));
  EXPECT_DOUBLE_EQ(Region::nowhere().clearance(0, 0), 0.0);
  // Every point nearer than the clearance is inside.
  for (double a = 0; a < 6.3; a += 0.1) {
    const double c = r.clearance(7, 1.5) * 0.999;
    EXPECT_TRUE(r.contains(7 + c * std::cos(a), 1.5 + c * std::sin(a))) << a;
  }
}

TEST(PositionKind, IntersectionMustNotBeEmpty) {
  PositionResourceKind pos;
  EXPECT_FALSE(pos.needs_capacity());
  auto cap = pos.capacity_from(std::nullopt);
  ASSERT_TRUE(cap.ok());
  EXPECT_FALSE(pos.capacity_from(3.0).ok()) << "φ_max of position is ∅, a number is a mistake";
  ResourceValue total = pos.compose(pos.identity(), Region::box(0, 2, 0, 2));
  total = pos.compose(total, Region::box(1, 3, 1, 3));
  EXPECT_TRUE(pos.fits(total, *cap));
  total = pos.compose(total, Region::box(5, 6, 5, 6));
  EXPECT_FALSE(pos.fits(total, *cap));
  EXPECT_FALSE(pos.check_value(1.0).ok());
  EXPECT_FALSE(pos.check_value(Region::box(0, INFINITY, 0, 1)).ok());
  Region bad = Region::everywhere();
  bad.keep_out({0, 0, -1});
  EXPECT_FALSE(pos.check_value(bad).ok());
}

TEST(ResourceKindRegistry, HasBuiltinsAndRefusesDuplicates) {
  auto reg = ResourceKindRegistry::with_builtins();
  for (const char* k : {"bandwidth", "cpu", "energy", "position"}) EXPECT_NE(reg.find(k), nullptr) << k;
  EXPECT_EQ(reg.find("gpu"), nullptr);
  Status dup = reg.add(std::make_shared<ScalarResourceKind>("cpu", "cores", "R+"));
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(dup.error().code(), ErrorCode::kAlreadyExists);
  EXPECT_TRUE(reg.add(std::make_shared<ScalarResourceKind>("gpu", "GB", "R+")).ok());
}

}  // namespace
}  // namespace comutar
