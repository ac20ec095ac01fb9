// Queries in the paper's notation: parsing, printing, validation and the demands they imply.
#include <gtest/gtest.h>

#include "comutar/query.hpp"

namespace comutar {
namespace {

TEST(Query, ParsesThePapersFirstExample) {
  auto q = parse_query("OBSTACLES,ANY,[0:-1s],[-2:3,0:4.5],15Hz,1cm,20s");
  ASSERT_TRUE(q.ok()) << q.error().message();
  EXPECT_EQ(q->type, "obstacles");
  EXPECT_TRUE(q->ids.empty());
  ASSERT_TRUE(q->time.has_value());
  EXPECT_DOUBLE_EQ(q->time->newest, 0.0);
  EXPECT_DOUBLE_EQ(q->time->oldest, -1.0);
  ASSERT_TRUE(q->position.has_value());
  EXPECT_DOUBLE_EQ(q->position->x0, -2);
  EXPECT_DOUBLE_EQ(q->position->y1, 4.5);
  EXPECT_DOUBLE_EQ(*q->rate_hz, 15.0);
  EXPECT_DOUBLE_EQ(*q->error, 0.01);
  EXPECT_DOUBLE_EQ(q->duration, 20.0);
  EXPECT_TRUE(q->reactive());
  EXPECT_FALSE(q->instantaneous());
}

TEST(Query, ParsesThePapersSecondExample) {
  auto q = parse_query("POSE,obj1,[0:-1s],ANY,15Hz,1cm,1min");
  ASSERT_TRUE(q.ok()) << q.error().message();
  EXPECT_EQ(q->type, "pose");
  EXPECT_EQ(q->ids, std::vector<std::string>{"obj1"});
  EXPECT_FALSE(q->position.has_value());
  EXPECT_DOUBLE_EQ(q->duration, 60.0);
}

TEST(Query, UnitsListsAndInstantaneousQueries) {
  auto q = parse_query("robot-pose, {r1; r2}, [-500ms:-2min], [0:50cm, -1m:1m], 2kHz, 5mm, ONCE");
  ASSERT_TRUE(q.ok()) << q.error().message();
  EXPECT_EQ(q->ids, (std::vector<std::string>{"r1", "r2"}));
  EXPECT_DOUBLE_EQ(q->time->newest, -0.5);
  EXPECT_DOUBLE_EQ(q->time->oldest, -120.0);
  EXPECT_DOUBLE_EQ(q->position->x1, 0.5);
  EXPECT_DOUBLE_EQ(*q->rate_hz, 2000.0);
  EXPECT_DOUBLE_EQ(*q->error, 0.005);
  EXPECT_TRUE(q->instantaneous());
  auto any = parse_query("RANGE_DATA,ANY,ANY,ANY,ANY,ANY,0");
  ASSERT_TRUE(any.ok()) << any.error().message();
  EXPECT_EQ(any->type, "range-data");
  EXPECT_FALSE(any->reactive());
}

TEST(Query, PrintsCanonicallyAndRoundTrips) {
  for (const char* text : {"OBSTACLES,ANY,[0:-1s],[-2m:3m,0:4.5m],15Hz,1cm,20s", "POSE,obj1,[0:-1s],ANY,15Hz,1cm,1min",
                           "ROBOT_POSE,{r1;r2},ANY,ANY,ANY,ANY,ONCE", "RANGE_DATA,ANY,[-1s:-10s],ANY,2.5Hz,5cm,90s",
                           // found by fuzz_query: printed with six digits, this became [-1s:-17778min]
                           "RANGE_DATA,ANY,[-1s:-1066676s],ANY,2.123456789Hz,5cm,90s",
                           // found by fuzz_query: a length this small printed as 0cm, read back as 0
                           "S,ANY,[0:-1s],[-3mm:2,8:0.0000000000000000000000000000000000002191751818653641387m],15Hz,2cm,20s",
                           "S,ANY,ANY,[-0.000000000001m:2,0:1],15Hz,2cm,20s"}) {
    auto q = parse_query(text);
    ASSERT_TRUE(q.ok()) << text << ": " << q.error().message();
    auto again = parse_query(q->to_string());
    ASSERT_TRUE(again.ok()) << q->to_string();
    EXPECT_EQ(*q, *again) << text << " -> " << q->to_string();
    EXPECT_EQ(again->to_string(), q->to_string()) << text;
  }
  EXPECT_EQ(parse_query("OBSTACLES,ANY,[0:-1s],[-2:3,0:4.5],15Hz,1cm,20s")->to_string(),
            "OBSTACLES,ANY,[0:-1s],[-2m:3m,0:4.5m],15Hz,1cm,20s");
}

// Each malformed query names the column of the fault.
void expect_fault(const char* text, std::size_t column, const char* words) {
  auto q = parse_query(text);
  ASSERT_FALSE(q.ok()) << text;
  const std::string& m = q.error().message();
  EXPECT_EQ(q.error().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(m.find("column " + std::to_string(column) + ":"), std::string::npos) << text << "\n" << m;
  EXPECT_NE(m.find(words), std::string::npos) << text << "\n" << m;
}

TEST(Query, MalformedTextIsAnErrorAtItsColumn) {
  expect_fault("", 1, "empty query");
  expect_fault("OBSTACLES,ANY,[0:-1s]", 15, "expected 7 fields");
  expect_fault("OBSTACLES,,[0:-1s],ANY,15Hz,1cm,20s", 11, "empty field");
  expect_fault("OBST@CLES,ANY,ANY,ANY,15Hz,1cm,20s", 5, "information type");
  expect_fault("OBSTACLES,ANY,[0:-1s,ANY,15Hz,1cm,20s", 37, "unclosed bracket");
  expect_fault("OBSTACLES,ANY,[0 -1s],ANY,15Hz,1cm,20s", 16, "expected ':'");
  expect_fault("OBSTACLES,ANY,[0:-1parsec],ANY,15Hz,1cm,20s", 20, "unknown unit 'parsec'");
  expect_fault("OBSTACLES,ANY,[-1s:0],ANY,15Hz,1cm,20s", 16, "ends before it starts");
  expect_fault("OBSTACLES,ANY,ANY,[0:1],15Hz,1cm,20s", 20, "expected [x0:x1,y0:y1]");
  expect_fault("OBSTACLES,ANY,ANY,ANY,fast,1cm,20s", 23, "expected a rate");
  expect_fault("OBSTACLES,ANY,ANY,ANY,15Hz,1cm,soon", 32, "expected a duration");
  expect_fault("OBSTACLES,ANY],ANY,ANY,15Hz,1cm,20s", 14, "unbalanced");
  // Found by fuzz_query (the 10^6 run of 2026-12-24): these parsed, and printed back as ANY, as
  // {x} or without the ';'.
  expect_fault("OBSTACLES,{AnY;x},ANY,ANY,15Hz,1cm,20s", 12, "is the keyword ANY, not an id");
  expect_fault("OBSTACLES,{*;x},ANY,ANY,15Hz,1cm,20s", 12, "is the keyword ANY, not an id");
  expect_fault("OBSTACLES,AnY;,ANY,ANY,15Hz,1cm,20s", 14, "empty id after ';'");
  expect_fault("OBSTACLES,{{x}},ANY,ANY,15Hz,1cm,20s", 12, "has a character an id may not have");
  // Found by fuzz_query: these parsed, and printed back as another query.
  expect_fault("OBSTACLES,ANY,[888888888808888888888888882s:-1s],ANY,1Hz,ANY,ONCE", 16, "out of range");
  expect_fault("OBSTACLES,ANY,ANY,ANY,infHz,1cm,20s", 23, "out of range");
  expect_fault("OBSTACLES,ANY,ANY,ANY,15Hz,nan,20s", 28, "out of range");
}

TEST(Query, ValidationCatchesWhatParsesButMakesNoSense) {
  auto types = InformationTypeRegistry::with_builtins();
  EXPECT_TRUE(parse_query("OBSTACLES,ANY,[0:-1s],[0:1,0:1],15Hz,1cm,20s")->validate(types).ok());
  Status unknown = parse_query("TEMPERATURE,ANY,ANY,ANY,1Hz,ANY,ONCE")->validate(types);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code(), ErrorCode::kNotFound);
  EXPECT_NE(unknown.message().find("unknown information type 'temperature'"), std::string::npos);
  EXPECT_NE(parse_query("OBSTACLES,ANY,ANY,ANY,0Hz,ANY,ONCE")->validate(types).message().find("must be positive"),
            std::string::npos);
  EXPECT_FALSE(parse_query("OBSTACLES,ANY,ANY,ANY,-5Hz,ANY,ONCE")->validate(types).ok());
  EXPECT_NE(parse_query("OBSTACLES,ANY,[2s:-1s],ANY,1Hz,ANY,ONCE")->validate(types).message().find("future"),
            std::string::npos);
  EXPECT_NE(parse_query("OBSTACLES,ANY,ANY,[3:1,0:1],1Hz,ANY,ONCE")->validate(types).message().find("ends before"),
            std::string::npos);
  EXPECT_FALSE(parse_query("OBSTACLES,ANY,ANY,ANY,1Hz,-1cm,ONCE")->validate(types).ok());
  EXPECT_FALSE(parse_query("OBSTACLES,ANY,ANY,ANY,1Hz,ANY,-3s")->validate(types).ok());
}

TEST(Query, DerivesItsBandwidthAndPositionDemands) {
  auto q = parse_query("RANGE_DATA,ANY,[0:-1s],[0:2,0:2],100Hz,1cm,20s");
  ASSERT_TRUE(q.ok());
  // §III-A.1: 100 Kbit samples at 100 samples/s is 10 Mb/s.
  EXPECT_DOUBLE_EQ(q->bandwidth_mbps(100000 / 8), 10.0);
  Region where = q->position_demand(5.0);
  EXPECT_TRUE(where.contains(-4.9, 1.0)) << "within sensor range of the region";
  EXPECT_FALSE(where.contains(-5.1, 1.0));
  auto anywhere = parse_query("RANGE_DATA,ANY,ANY,ANY,ANY,ANY,ONCE");
  EXPECT_DOUBLE_EQ(anywhere->bandwidth_mbps(1000), 0.0);
  EXPECT_FALSE(anywhere->position_demand(5.0).bounds().has_value());
}

}  // namespace
}  // namespace comutar
