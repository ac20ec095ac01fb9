// Sensor databases: history bounded by depth and window, the metadata check, instantaneous
// answers and time-extended streams downsampled to the asked rate.
#include <gtest/gtest.h>

#include "comutar/types.hpp"
#include "dataplane/sensor_database.hpp"

namespace comutar {
namespace {

Record pose(const std::string& id, double x, double y, Time t) {
  RobotPose p;
  p.robot_id = id;
  p.pose = {x, y, 0};
  return {Sample::of(p, t), id, std::make_pair(x, y)};
}

Query q(const char* text) {
  auto r = parse_query(text);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
  return r.value();
}

SensorDatabase poses(std::size_t depth = 100, double window = 10.0) {
  return SensorDatabase({"robot-pose", {"r1", "r2"}, Aabb{-10, 10, -10, 10}, 20.0, 0.01}, depth, window);
}

TEST(SensorDatabase, DropsOldDataPredictably) {
  auto db = poses(5, 1.0);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(db.insert(pose("r1", i, 0, 0.1 * i), 0.1 * i).ok());
  EXPECT_EQ(db.size(), 5u) << "depth bounds the history";
  EXPECT_DOUBLE_EQ(db.interval()->first, 0.5);
  EXPECT_DOUBLE_EQ(db.interval()->second, 0.9);
  db.advance(2.0);
  EXPECT_EQ(db.size(), 0u) << "nothing older than the window survives";
  ASSERT_TRUE(db.insert(pose("r1", 0, 0, 3.0), 3.0).ok());
  ASSERT_TRUE(db.insert(pose("r1", 0, 0, 2.5), 3.0).ok());
  EXPECT_DOUBLE_EQ(db.interval()->first, 2.5) << "late samples are stored in stamp order";
}

TEST(SensorDatabase, RefusesSamplesOfAnotherType) {
  auto db = poses();
  Status s = db.insert({Sample::of(Obstacles{}, 0), "", std::nullopt}, 0);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(db.size(), 0u);
}

TEST(SensorDatabase, MetadataCheckSaysWhyNot) {
  auto db = poses(100, 2.0);
  ASSERT_TRUE(db.insert(pose("r1", 1, 1, 0.0), 0.0).ok());
  EXPECT_TRUE(db.can_serve(q("ROBOT_POSE,r1,[0:-1s],ANY,15Hz,5cm,ONCE"), 0.5).ok());
  EXPECT_NE(db.can_serve(q("OBSTACLES,ANY,ANY,ANY,ANY,ANY,ONCE"), 0).message().find("not obstacles"), std::string::npos);
  EXPECT_FALSE(db.can_serve(q("ROBOT_POSE,r9,ANY,ANY,ANY,ANY,ONCE"), 0).ok());
  EXPECT_FALSE(db.can_serve(q("ROBOT_POSE,ANY,ANY,[20:30,20:30],ANY,ANY,ONCE"), 0).ok());
  EXPECT_NE(db.can_serve(q("ROBOT_POSE,ANY,ANY,ANY,50Hz,ANY,10s"), 0).message().find("20 Hz"), std::string::npos);
  EXPECT_NE(db.can_serve(q("ROBOT_POSE,ANY,ANY,ANY,ANY,1mm,10s"), 0).message().find("error"), std::string::npos);
  EXPECT_NE(db.can_serve(q("ROBOT_POSE,ANY,[0:-5s],ANY,ANY,ANY,ONCE"), 0).message().find("2 s of history"),
            std::string::npos);
  EXPECT_NE(db.can_serve(q("ROBOT_POSE,ANY,[0:-1s],ANY,ANY,ANY,ONCE"), 1.5).message().find("no matching data"),
            std::string::npos)
      << "instantaneous: the data must already be there";
  EXPECT_TRUE(db.can_serve(q("ROBOT_POSE,ANY,[0:-1s],ANY,10Hz,ANY,20s"), 1.5).ok())
      << "time-extended: the stream will bring it";
}

TEST(SensorDatabase, InstantaneousAnswerSelectsByIdPositionAndTime) {
  auto db = poses();
  ASSERT_TRUE(db.insert(pose("r1", 1, 1, 1.0), 1.0).ok());
  ASSERT_TRUE(db.insert(pose("r2", 5, 5, 1.5), 1.5).ok());
  ASSERT_TRUE(db.insert(pose("r1", 2, 2, 2.0), 2.0).ok());
  EXPECT_EQ(db.select(q("ROBOT_POSE,r1,ANY,ANY,ANY,ANY,ONCE"), 2.0).size(), 2u);
  EXPECT_EQ(db.select(q("ROBOT_POSE,ANY,ANY,[4:6,4:6],ANY,ANY,ONCE"), 2.0).size(), 1u);
  auto recent = db.select(q("ROBOT_POSE,ANY,[0:-0.6s],ANY,ANY,ANY,ONCE"), 2.0);
  ASSERT_EQ(recent.size(), 2u);
  EXPECT_EQ(recent[0].id, "r2");
  EXPECT_EQ(db.select(q("ROBOT_POSE,{r1;r2},[-0.2s:-0.8s],ANY,ANY,ANY,ONCE"), 2.0).size(), 1u);
}

TEST(SensorDatabase, TimeExtendedStreamIsDownsampledAndEnds) {
  auto db = poses();
  std::vector<Time> got;
  auto sub = db.subscribe(q("ROBOT_POSE,r1,[0:-1s],ANY,5Hz,ANY,2s"), 0.0, [&](const Record& r) { got.push_back(r.sample.stamp()); });
  ASSERT_TRUE(sub.ok()) << sub.error().message();
  for (int i = 0; i <= 60; ++i) {  // 20 Hz for 3 s
    const Time t = 0.05 * i;
    ASSERT_TRUE(db.insert(pose(i % 2 ? "r2" : "r1", 0, 0, t), t).ok());
  }
  // r1 samples every 0.1 s, downsampled to 5 Hz, only during the 2 s the query lasts.
  ASSERT_EQ(got.size(), 11u);
  EXPECT_NEAR(got[1] - got[0], 0.2, 1e-9);
  EXPECT_LE(got.back(), 2.0 + 1e-9);
  EXPECT_EQ(db.subscriptions(), 0u) << "ended with its duration";
}

TEST(SensorDatabase, SubscriptionReplaysItsWindowAndCanBeCancelled) {
  auto db = poses();
  ASSERT_TRUE(db.insert(pose("r1", 0, 0, 0.2), 0.2).ok());
  ASSERT_TRUE(db.insert(pose("r1", 0, 0, 0.9), 0.9).ok());
  int n = 0;
  auto sub = db.subscribe(q("ROBOT_POSE,ANY,[0:-0.5s],ANY,ANY,ANY,10s"), 1.0, [&](const Record&) { ++n; });
  ASSERT_TRUE(sub.ok());
  EXPECT_EQ(n, 1) << "the history within the window comes first";
  db.cancel(*sub);
  ASSERT_TRUE(db.insert(pose("r1", 0, 0, 1.1), 1.1).ok());
  EXPECT_EQ(n, 1);
  auto refused = db.subscribe(q("ROBOT_POSE,ANY,ANY,ANY,100Hz,ANY,10s"), 1.0, [&](const Record&) {});
  EXPECT_FALSE(refused.ok());
}

}  // namespace
}  // namespace comutar
