#include "model/response_time.hpp"

#include <gtest/gtest.h>

namespace comutar {
namespace {

TEST(ResponseTime, WaitsTheCeilingUntilAnAnswerIsMeasured) {
  ResponseTime r;
  EXPECT_DOUBLE_EQ(r.wait(1.0, 4.0), 4.0);
  r.observe(-1.0);  // not a delay
  EXPECT_EQ(r.samples(), 0u);
}

TEST(ResponseTime, FastAnswersKeepTheConfiguredWindow) {
  ResponseTime r;
  for (int i = 0; i < 20; ++i) r.observe(0.01);
  EXPECT_NEAR(r.smoothed(), 0.01, 1e-9);
  EXPECT_DOUBLE_EQ(r.wait(1.0, 4.0), 1.0);
}

// Retransmitted answers (loss repaired by a heartbeat a few tenths later) lengthen the wait
// past the floor, never past the ceiling, and it comes back down when the delays do.
TEST(ResponseTime, DelaysFromRetransmissionLengthenTheWaitWithinTheCeiling) {
  ResponseTime r;
  for (int i = 0; i < 20; ++i) r.observe(i % 3 == 0 ? 0.9 : 0.05);
  const double lossy = r.wait(1.0, 4.0);
  EXPECT_GT(lossy, 1.0);
  EXPECT_LE(lossy, 4.0);
  for (int i = 0; i < 10; ++i) r.observe(5.0);
  EXPECT_DOUBLE_EQ(r.wait(1.0, 4.0), 4.0);
  for (int i = 0; i < 60; ++i) r.observe(0.02);
  EXPECT_DOUBLE_EQ(r.wait(1.0, 4.0), 1.0);
}

TEST(ResponseTime, ACeilingBelowTheFloorIsTheFloor) {
  ResponseTime r;
  r.observe(3.0);
  EXPECT_DOUBLE_EQ(r.wait(2.0, 1.0), 2.0);
}

}  // namespace
}  // namespace comutar
