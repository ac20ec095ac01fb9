// The query -> QoS mapping of docs/qos.md, as values (the data-plane tests prove each row on
// real participants).
#include <gtest/gtest.h>

#include "dataplane/connection_qos.hpp"

namespace comutar {
namespace {

const InformationTypeRegistry kTypes = InformationTypeRegistry::with_builtins();

ConnectionQos reader(const char* query, double producer_rate, const char* type = "robot-pose") {
  return derive_reader_qos(parse_query(query).value(), *kTypes.find(type), producer_rate);
}

TEST(ConnectionQos, ReactiveQueryIsBestEffortVolatileWithADeadline) {
  ConnectionQos qos = reader("ROBOT_POSE,ANY,[0:-1s],ANY,15Hz,1cm,20s", 15);
  EXPECT_EQ(qos.reliability, Reliability::kBestEffort);
  EXPECT_EQ(qos.durability, Durability::kVolatile);
  ASSERT_TRUE(qos.deadline.has_value());
  EXPECT_DOUBLE_EQ(*qos.deadline, kDeadlineTolerance / 15.0);
  EXPECT_EQ(qos.history_depth, 15u) << "1 s of window at 15 Hz";
  EXPECT_DOUBLE_EQ(*qos.lifespan, 1.0);
  EXPECT_DOUBLE_EQ(qos.lifetime, 20.0);
  EXPECT_FALSE(qos.downsample_period.has_value());
}

TEST(ConnectionQos, DeliberativeQueryIsReliableTransientLocal) {
  ConnectionQos qos = reader("ROBOT_POSE,ANY,[0:-30s],ANY,ANY,ANY,ONCE", 10);
  EXPECT_EQ(qos.reliability, Reliability::kReliable);
  EXPECT_EQ(qos.durability, Durability::kTransientLocal);
  EXPECT_FALSE(qos.deadline.has_value());
  EXPECT_EQ(qos.history_depth, 300u) << "30 s at the producer's 10 Hz";
  EXPECT_DOUBLE_EQ(qos.lifetime, 0.0);
  EXPECT_EQ(reader("ROBOT_POSE,ANY,ANY,ANY,ANY,ANY,ONCE", 10).history_depth, kMaxHistoryDepth);
  EXPECT_EQ(reader("ROBOT_POSE,ANY,[0:-1h],ANY,ANY,ANY,ONCE", 100).history_depth, kMaxHistoryDepth) << "capped";
}

TEST(ConnectionQos, IdsAndPositionBecomeAContentFilter) {
  ConnectionQos qos = reader("ROBOT_POSE,{r1;r2},ANY,[0:1,-2:2],5Hz,ANY,1min", 5);
  EXPECT_EQ(qos.filter_expression, "(robot_id = %0 OR robot_id = %1) AND x >= %2 AND x <= %3 AND y >= %4 AND y <= %5");
  EXPECT_EQ(qos.filter_parameters, (std::vector<std::string>{"'r1'", "'r2'", "0", "1", "-2", "2"}));
  ConnectionQos box = reader("BOX_POSE,box1,ANY,ANY,5Hz,ANY,1min", 5, "box-pose");
  EXPECT_EQ(box.filter_expression, "box_id = %0");
  ConnectionQos obstacles = reader("OBSTACLES,ANY,ANY,[0:1,0:1],5Hz,ANY,1min", 5, "obstacles");
  EXPECT_TRUE(obstacles.filter_expression.empty()) << "obstacles have no x/y field: filtered in the database";
}

TEST(ConnectionQos, SlowerConsumerIsDownsampled) {
  EXPECT_DOUBLE_EQ(*reader("ROBOT_POSE,ANY,ANY,ANY,10Hz,ANY,10s", 50).downsample_period, 0.1);
  EXPECT_FALSE(reader("ROBOT_POSE,ANY,ANY,ANY,10Hz,ANY,10s", 10).downsample_period.has_value());
}

TEST(ConnectionQos, WriterOffersTheStrongestQos) {
  ConnectionQos w = derive_writer_qos(50, 5.0, 20.0);
  EXPECT_EQ(w.reliability, Reliability::kReliable);
  EXPECT_EQ(w.durability, Durability::kTransientLocal);
  EXPECT_EQ(w.history_depth, 50u);
  EXPECT_DOUBLE_EQ(*w.lifespan, 5.0);
  EXPECT_DOUBLE_EQ(*w.deadline, kDeadlineTolerance / 20.0);
  // A query at most the production rate requests a deadline at least as long: compatible.
  EXPECT_GE(*reader("ROBOT_POSE,ANY,ANY,ANY,20Hz,ANY,10s", 20).deadline, *w.deadline);
  EXPECT_NE(w.describe().find("reliability=reliable durability=transient_local history=keep_last(50)"), std::string::npos);
}

}  // namespace
}  // namespace comutar
