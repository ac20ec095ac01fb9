// The query protocol over real participants: broadcast, answers from producers that can serve,
// connection with derived QoS, teardown at the end of the duration, and the bad inputs.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <thread>

#include "comutar/types.hpp"
#include "dataplane/query_service.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using namespace std::chrono_literals;

using test::wait_until;

Query q(const char* text) { return parse_query(text).value(); }

Record pose(const std::string& id, double x, double t) {
  RobotPose p;
  p.robot_id = id;
  p.pose = {x, 0, 0};
  p.stamp = t;
  return {Sample::of(p, t), id, std::make_pair(x, 0.0)};
}

class QueryServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    DataPlaneOptions o;
    o.domain_id = test::unique_domain(100, 139);
    o.liveliness_lease = 1.0;
    producer_plane = std::move(DataPlane::create(o, types).value());
    consumer_plane = std::move(DataPlane::create(o, types).value());
    producer = std::make_unique<QueryService>(*producer_plane, types, "prod");
    consumer = std::make_unique<QueryService>(*consumer_plane, types, "cons");
    poses = std::make_shared<SensorDatabase>(DatabaseMetadata{"robot-pose", {"prod"}, std::nullopt, 20.0, 0.01}, 100, 5.0);
    ASSERT_TRUE(producer->publish("localize", "pose", poses).ok());
    auto scans = std::make_shared<SensorDatabase>(DatabaseMetadata{"range-data", {}, std::nullopt, 10.0, 0.02}, 10, 1.0);
    ASSERT_TRUE(producer->publish("laser", "scan", scans).ok());
  }
  void TearDown() override {
    consumer.reset();
    producer.reset();
  }
  InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  std::unique_ptr<DataPlane> producer_plane, consumer_plane;
  std::unique_ptr<QueryService> producer, consumer;
  std::shared_ptr<SensorDatabase> poses;
};

TEST_F(QueryServiceTest, ProducersThatCanServeAnswer) {
  auto answers = consumer->ask(q("ROBOT_POSE,prod,[0:-1s],ANY,10Hz,ANY,2s"), 5.0, 1);
  ASSERT_TRUE(answers.ok()) << answers.error().message();
  ASSERT_EQ(answers->size(), 1u);
  const QueryAnswerMessage& a = answers->front();
  EXPECT_EQ(a.producer, "prod");
  EXPECT_EQ(a.instance, "localize");
  EXPECT_EQ(a.topic, "rt/prod/localize/pose");
  EXPECT_EQ(a.type_name, "robot-pose");
  EXPECT_DOUBLE_EQ(a.rate_hz, 20.0);
  // 50 Hz of range data is more than the 10 Hz laser produces: nobody answers.
  auto none = consumer->ask(q("RANGE_DATA,ANY,[0:-1s],ANY,50Hz,ANY,2s"), 0.5);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

TEST_F(QueryServiceTest, ConnectionStreamsAtTheQueriedRateAndEndsWithItsDuration) {
  auto answers = consumer->ask(q("ROBOT_POSE,prod,[0:-1s],ANY,10Hz,ANY,1s"), 5.0, 1);
  ASSERT_TRUE(answers.ok() && answers->size() == 1);
  std::mutex m;
  std::vector<double> stamps;
  ReaderEvents events;
  events.on_sample = [&](const Sample& s) {
    std::lock_guard<std::mutex> lock(m);
    stamps.push_back(s.stamp());
  };
  auto connection = consumer->connect(q("ROBOT_POSE,prod,[0:-1s],ANY,10Hz,ANY,1s"), answers->front(), events);
  ASSERT_TRUE(connection.ok()) << connection.error().message();
  EXPECT_EQ((*connection)->qos().reliability, Reliability::kBestEffort);
  EXPECT_DOUBLE_EQ(*(*connection)->qos().downsample_period, 0.1);
  ASSERT_TRUE(wait_until([&] { return (*connection)->matched_writers() == 1; }));
  // 20 Hz for 1.6 s of wall time; the connection lasts 1 s and takes 10 Hz of it.
  for (int i = 0; i < 32; ++i) {
    ASSERT_TRUE(producer->feed("localize", "pose", pose("prod", i, 0.05 * i)).ok());
    std::this_thread::sleep_for(50ms);
    consumer->tick();
  }
  EXPECT_FALSE((*connection)->open()) << "torn down when its duration ended";
  std::lock_guard<std::mutex> lock(m);
  EXPECT_GE(stamps.size(), 5u);
  EXPECT_LE(stamps.size(), 12u) << "10 Hz for about 1 s";
  for (std::size_t i = 1; i < stamps.size(); ++i) EXPECT_GE(stamps[i] - stamps[i - 1], 0.1 - 1e-9);
}

TEST_F(QueryServiceTest, BadQueriesAreClearErrors) {
  auto unknown = consumer->ask(q("TEMPERATURE,ANY,ANY,ANY,1Hz,ANY,ONCE"), 0.5);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message().find("unknown information type"), std::string::npos);
  auto zero_rate = consumer->ask(q("ROBOT_POSE,ANY,ANY,ANY,0Hz,ANY,ONCE"), 0.5);
  ASSERT_FALSE(zero_rate.ok());
  EXPECT_NE(zero_rate.error().message().find("must be positive"), std::string::npos);
  EXPECT_FALSE(consumer->ask(q("ROBOT_POSE,ANY,ANY,ANY,1Hz,ANY,ONCE"), 0.0).ok());
  // Once the peers have matched (a first query got its answer), a peer sends garbage: the
  // producer ignores it, counts it, and keeps serving.
  auto fine = consumer->ask(q("ROBOT_POSE,ANY,ANY,ANY,ANY,ANY,ONCE"), 5.0, 1);
  ASSERT_TRUE(fine.ok());
  ASSERT_EQ(fine->size(), 1u);
  ASSERT_TRUE(consumer_plane->send_query({"evil/1", "evil", "NOT A QUERY", 1.0}).ok());
  ASSERT_TRUE(consumer_plane->send_query({"evil/2", "evil", "PIZZA,ANY,ANY,ANY,1Hz,ANY,ONCE", 1.0}).ok());
  ASSERT_TRUE(wait_until([&] { return producer->malformed_queries() == 2; }));
  auto again = consumer->ask(q("ROBOT_POSE,ANY,ANY,ANY,ANY,ANY,ONCE"), 5.0, 1);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->size(), 1u);
  // An answer naming a type nobody knows, or another type than the query's, is refused.
  QueryAnswerMessage hologram = fine->front();
  hologram.type_name = "hologram";
  EXPECT_FALSE(consumer->connect(q("ROBOT_POSE,ANY,ANY,ANY,ANY,ANY,ONCE"), hologram, {}).ok());
  QueryAnswerMessage wrong = fine->front();
  wrong.type_name = "range-data";
  EXPECT_FALSE(consumer->connect(q("ROBOT_POSE,ANY,ANY,ANY,ANY,ANY,ONCE"), wrong, {}).ok());
}

TEST_F(QueryServiceTest, ProducerThatDiesMidStreamIsReported) {
  const Query query = q("ROBOT_POSE,prod,[0:-1s],ANY,20Hz,ANY,30s");
  auto answers = consumer->ask(query, 5.0, 1);
  ASSERT_TRUE(answers.ok() && answers->size() == 1);
  std::atomic<int> missed{0};
  std::atomic<int> alive{-1};
  std::atomic<int> samples{0};
  ReaderEvents events;
  events.on_sample = [&](const Sample&) { ++samples; };
  events.on_deadline_missed = [&] { ++missed; };
  events.on_liveliness = [&](int n) { alive = n; };
  auto connection = consumer->connect(query, answers->front(), events);
  ASSERT_TRUE(connection.ok());
  ASSERT_TRUE(wait_until([&] { return (*connection)->matched_writers() == 1; }));
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(producer->feed("localize", "pose", pose("prod", i, 0.05 * i)).ok());
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(wait_until([&] { return samples.load() > 0; }));
  producer.reset();
  producer_plane.reset();  // the producer's process is gone
  EXPECT_TRUE(wait_until([&] { return missed.load() > 0; }, 3000ms)) << "its deadline was missed";
  EXPECT_TRUE(wait_until([&] { return (*connection)->matched_writers() == 0 || alive.load() == 0; }, 5000ms));
  consumer->tick();  // nothing hangs
}

}  // namespace
}  // namespace comutar
