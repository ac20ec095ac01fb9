// The ledger: Eq. 3-5 and the admission test that opens Alg. 1, on the paper's examples.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "model/resource_ledger.hpp"

namespace comutar {
namespace {

std::shared_ptr<const ResourceKind> bandwidth() {
  return std::make_shared<ScalarResourceKind>("bandwidth", "Mb/s", "R+");
}

Demand bw(const std::string& holder, double mbps) {
  return {holder, "bandwidth", ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", mbps), nullptr};
}

class LedgerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ledger.add_resource("bandwidth", bandwidth(), 100.0).ok());
    ASSERT_TRUE(ledger.add_resource("position", std::make_shared<PositionResourceKind>(), Region::nowhere()).ok());
  }
  ResourceLedger ledger{"r1"};
};

// §III-A.1: 100 Kbit samples at 100 Hz (10 Mb/s), 40 Mb/s and 30 Mb/s share a 100 Mb/s link.
TEST_F(LedgerTest, PaperBandwidthExampleFits) {
  ASSERT_TRUE(ledger.reserve({bw("r1/a1", 100e3 * 100 / 1e6)}, 0).ok());
  ASSERT_TRUE(ledger.reserve({bw("r1/a2", 40)}, 0).ok());
  Admission a = ledger.check({bw("r1/a3", 30)}, 0);
  EXPECT_TRUE(a.admitted());
  ASSERT_EQ(a.explanations.size(), 1u);
  EXPECT_NE(a.explanations[0].find("= 80 Mb/s ≤ 100 Mb/s"), std::string::npos) << a.explanations[0];
  ASSERT_TRUE(ledger.reserve({bw("r1/a3", 30)}, 0).ok());
  auto usage = ledger.usage(0);
  EXPECT_DOUBLE_EQ(std::get<double>(usage[0].load), 80.0);
}

// Its failing twin: a fourth action of 30 Mb/s would need 110 Mb/s.
TEST_F(LedgerTest, PaperBandwidthExampleFailingTwin) {
  ASSERT_TRUE(ledger.reserve({bw("r1/a1", 10), bw("r1/a2", 40), bw("r1/a3", 30)}, 0).ok());
  Admission a = ledger.check({bw("r1/a4", 30)}, 0);
  ASSERT_FALSE(a.admitted());
  ASSERT_EQ(a.refusals.size(), 1u);
  EXPECT_NE(a.refusals[0].find("= 110 Mb/s > 100 Mb/s"), std::string::npos) << a.refusals[0];
  Status s = ledger.reserve({bw("r1/a4", 30)}, 0);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code(), ErrorCode::kResourceExceeded);
  EXPECT_EQ(ledger.demand_count(), 3u) << "a refused reservation reserves nothing";
  EXPECT_EQ(ledger.release("r1/a2"), 1u);
  EXPECT_TRUE(ledger.check({bw("r1/a4", 30)}, 0).admitted()) << "releasing makes room";
}

TEST_F(LedgerTest, ReservationOfSeveralDemandsIsAllOrNothing) {
  Status s = ledger.reserve({bw("r1/x", 60), bw("r1/y", 60)}, 0);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(ledger.demand_count(), 0u);
}

TEST_F(LedgerTest, ConstraintFunctionsAreEvaluatedAtTheTimeAsked) {
  Demand ramp{"r1/ramp", "bandwidth",
              ConstraintFunction(ResourceRef::self("bandwidth"), "bandwidth", [](Time t) { return 10.0 * t; }), nullptr};
  ASSERT_TRUE(ledger.reserve({ramp}, 1.0).ok());
  EXPECT_TRUE(ledger.check({bw("r1/b", 50)}, 5.0).admitted());   // 50 + 50
  EXPECT_FALSE(ledger.check({bw("r1/b", 50)}, 6.0).admitted());  // 60 + 50
}

TEST_F(LedgerTest, PositionDemandsIntersect) {
  auto box = [](const std::string& h, double x0, double x1) {
    return Demand{h, "position",
                  ConstraintFunction::constant(ResourceRef::self("position"), "position", Region::box(x0, x1, 0, 1)),
                  nullptr};
  };
  ASSERT_TRUE(ledger.reserve({box("r1/survey", 0, 4)}, 0).ok());
  EXPECT_TRUE(ledger.check({box("r1/transport", 3, 8)}, 0).admitted());
  Admission a = ledger.check({box("r1/far", 5, 8)}, 0);
  ASSERT_FALSE(a.admitted());
  EXPECT_NE(a.refusals[0].find("= ∅"), std::string::npos) << a.refusals[0];
}

TEST_F(LedgerTest, AbsurdDemandsAreRefusedWithAReason) {
  Admission neg = ledger.check({bw("r1/neg", -20)}, 0);
  ASSERT_FALSE(neg.admitted());
  EXPECT_NE(neg.refusals[0].find("negative"), std::string::npos);
  Admission nan = ledger.check({bw("r1/nan", std::nan(""))}, 0);
  ASSERT_FALSE(nan.admitted());
  EXPECT_NE(nan.refusals[0].find("finite"), std::string::npos);
  Demand wrong{"r1/wrong", "bandwidth",
               ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", Region::everywhere()), nullptr};
  EXPECT_FALSE(ledger.check({wrong}, 0).admitted());
  Demand throws{"r1/throws", "bandwidth",
                ConstraintFunction(ResourceRef::self("bandwidth"), "bandwidth",
                                   [](Time) -> ResourceValue { throw std::runtime_error("no idea"); }),
                nullptr};
  Admission t = ledger.check({throws}, 0);
  ASSERT_FALSE(t.admitted());
  EXPECT_NE(t.refusals[0].find("no idea"), std::string::npos);
  Admission missing = ledger.check({Demand{"r1/m", "gpu", ConstraintFunction::constant({}, "cpu", 1.0), nullptr}}, 0);
  ASSERT_FALSE(missing.admitted());
  EXPECT_NE(missing.refusals[0].find("does not have"), std::string::npos);
  EXPECT_EQ(ledger.demand_count(), 0u);
}

TEST_F(LedgerTest, RefusesDuplicateAndMalformedResources) {
  EXPECT_FALSE(ledger.add_resource("bandwidth", bandwidth(), 10.0).ok());
  EXPECT_FALSE(ledger.add_resource("wifi", bandwidth(), -1.0).ok());
  EXPECT_FALSE(ledger.add_resource("wifi", bandwidth(), std::nan("")).ok());
  EXPECT_FALSE(ledger.add_resource("wifi", nullptr, 1.0).ok());
}

}  // namespace
}  // namespace comutar
