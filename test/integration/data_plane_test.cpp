// The data plane with real Fast DDS participants: every row of docs/qos.md, presence, and the
// bad inputs. Each test uses its own domain id so parallel tests never meet. Tests wait for
// events (matching, samples), never a fixed time, except where the row is about time itself.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <thread>

#include "comutar/types.hpp"
#include "dataplane/connection_qos.hpp"
#include "dataplane/data_plane.hpp"
#include "dispatch/task_client.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using namespace std::chrono_literals;

using test::wait_until;

int domain_for_this_test() { return test::unique_domain(100, 139); }

Query q(const char* text) { return parse_query(text).value(); }

Sample pose_sample(const std::string& id, double x, double y, double stamp) {
  RobotPose p;
  p.robot_id = id;
  p.pose = {x, y, 0.0};
  p.stamp = stamp;
  return Sample::of(p, stamp);
}

// Collects what a reader receives, thread-safely.
struct Inbox {
  std::mutex mutex;
  std::vector<Sample> samples;
  std::atomic<int> deadline_missed{0};
  std::atomic<int> alive{-1};
  std::vector<std::string> errors;
  ReaderEvents events() {
    ReaderEvents e;
    e.on_sample = [this](const Sample& s) {
      std::lock_guard<std::mutex> lock(mutex);
      samples.push_back(s);
    };
    e.on_deadline_missed = [this] { ++deadline_missed; };
    e.on_liveliness = [this](int n) { alive = n; };
    e.on_error = [this](const std::string& m) {
      std::lock_guard<std::mutex> lock(mutex);
      errors.push_back(m);
    };
    return e;
  }
  std::size_t size() {
    std::lock_guard<std::mutex> lock(mutex);
    return samples.size();
  }
  std::vector<std::string> ids() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<std::string> out;
    for (const auto& s : samples) out.push_back(s.get<RobotPose>()->robot_id);
    return out;
  }
};

class DataPlaneTest : public ::testing::Test {
 protected:
  void SetUp() override {
    DataPlaneOptions o;
    o.domain_id = domain_for_this_test();
    o.liveliness_lease = 1.0;
    o.participant_name = "producer";
    auto a = DataPlane::create(o, types);
    ASSERT_TRUE(a.ok()) << a.error().message();
    producer = std::move(*a);
    o.participant_name = "consumer";
    auto b = DataPlane::create(o, types);
    ASSERT_TRUE(b.ok()) << b.error().message();
    consumer = std::move(*b);
  }
  std::unique_ptr<SampleReader> reader(const Query& query, double producer_rate, Inbox& inbox,
                                       const std::string& topic = "rt/r1/localize/pose") {
    ConnectionQos qos = derive_reader_qos(query, *types.find("robot-pose"), producer_rate);
    auto r = consumer->create_reader(topic, "robot-pose", qos, inbox.events());
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
    return r.ok() ? std::move(*r) : nullptr;
  }
  std::unique_ptr<SampleWriter> writer(std::size_t depth, double window, double rate,
                                       const std::string& topic = "rt/r1/localize/pose") {
    auto w = producer->create_writer(topic, "robot-pose", derive_writer_qos(depth, window, rate));
    EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message());
    return w.ok() ? std::move(*w) : nullptr;
  }

  InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  std::unique_ptr<DataPlane> producer;
  std::unique_ptr<DataPlane> consumer;
};

// Row: rate -> DEADLINE. A producer that stops (a halted sensor) misses it; consumers are told.
TEST_F(DataPlaneTest, RateBecomesDeadlineAndASilentProducerIsReported) {
  auto w = writer(10, 5.0, 20.0);
  Inbox inbox;
  auto r = reader(q("ROBOT_POSE,ANY,[0:-1s],ANY,10Hz,ANY,20s"), 20.0, inbox);
  ASSERT_TRUE(wait_until([&] { return r->matched_writers() == 1 && w->matched_readers() == 1; }));
  for (int i = 0; i < 10; ++i) {  // 20 Hz for 0.5 s: well inside the 0.2 s deadline
    ASSERT_TRUE(w->write(pose_sample("r1", i, 0, 0.05 * i)).ok());
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(inbox.deadline_missed.load(), 0);
  EXPECT_GE(inbox.size(), 5u);
  // The sensor halts: within a few deadline periods the consumer hears about it.
  EXPECT_TRUE(wait_until([&] { return inbox.deadline_missed.load() > 0; }, 2000ms));
}

// Row: database depth -> writer HISTORY depth: a late joiner gets at most the last `depth` samples.
TEST_F(DataPlaneTest, HistoryDepthBoundsWhatALateJoinerGets) {
  auto w = writer(3, 30.0, 10.0);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(w->write(pose_sample("r1", i, 0, 0.1 * i)).ok());
  Inbox inbox;
  auto r = reader(q("ROBOT_POSE,ANY,[0:-5s],ANY,ANY,ANY,30s"), 10.0, inbox);  // deliberative
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 3; }));
  std::this_thread::sleep_for(200ms);  // nothing more may come
  std::lock_guard<std::mutex> lock(inbox.mutex);
  ASSERT_EQ(inbox.samples.size(), 3u);
  EXPECT_DOUBLE_EQ(inbox.samples.front().get<RobotPose>()->pose.x, 7.0) << "the newest three";
}

// Row: database window -> LIFESPAN: samples older than the window are gone for late joiners.
TEST_F(DataPlaneTest, LifespanExpiresOldSamples) {
  auto w = writer(100, 0.3, 10.0);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(w->write(pose_sample("r1", i, 0, 0.1 * i)).ok());
  std::this_thread::sleep_for(600ms);  // twice the lifespan
  ASSERT_TRUE(w->write(pose_sample("r1", 99, 0, 1.0)).ok());
  Inbox inbox;
  auto r = reader(q("ROBOT_POSE,ANY,[0:-10s],ANY,ANY,ANY,30s"), 10.0, inbox);
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 1; }));
  std::this_thread::sleep_for(200ms);
  std::lock_guard<std::mutex> lock(inbox.mutex);
  ASSERT_EQ(inbox.samples.size(), 1u) << "the expired five are not delivered";
  EXPECT_DOUBLE_EQ(inbox.samples[0].get<RobotPose>()->pose.x, 99.0);
}

// Row: reactive -> BEST_EFFORT + VOLATILE (fresh data only); deliberative -> RELIABLE +
// TRANSIENT_LOCAL (the history too).
TEST_F(DataPlaneTest, ReactiveQueriesGetOnlyNewDataDeliberativeOnesGetHistory) {
  auto w = writer(50, 30.0, 10.0);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(w->write(pose_sample("r1", i, 0, 0.1 * i)).ok());
  Inbox reactive;
  Inbox deliberative;
  auto rr = reader(q("ROBOT_POSE,ANY,[0:-1s],ANY,10Hz,ANY,20s"), 10.0, reactive);
  auto rd = reader(q("ROBOT_POSE,ANY,[0:-10s],ANY,ANY,ANY,20s"), 10.0, deliberative);
  ASSERT_TRUE(wait_until([&] { return w->matched_readers() == 2; }));
  ASSERT_TRUE(wait_until([&] { return deliberative.size() >= 5; }));
  EXPECT_EQ(reactive.size(), 0u) << "a reactive consumer does not want stale samples";
  ASSERT_TRUE(w->write(pose_sample("r1", 5, 0, 0.5)).ok());
  EXPECT_TRUE(wait_until([&] { return reactive.size() == 1 && deliberative.size() == 6; }));
}

// Row: id -> content filter on the type's id field.
TEST_F(DataPlaneTest, IdsBecomeAContentFilter) {
  auto w = writer(10, 30.0, 10.0, "rt/team/poses");
  Inbox inbox;
  // Deliberative (RELIABLE): what is asserted is the filter, not best-effort delivery under load
  // (a 10 Hz query lost a sample once in a parallel test run).
  auto r = reader(q("ROBOT_POSE,{r1;r3},ANY,ANY,ANY,ANY,20s"), 10.0, inbox, "rt/team/poses");
  ASSERT_TRUE(wait_until([&] { return w->matched_readers() == 1 && r->matched_writers() == 1; }));
  for (const char* id : {"r1", "r2", "r3", "r2", "r1"}) {
    ASSERT_TRUE(w->write(pose_sample(id, 0, 0, 1.0)).ok());
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 3; }));
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(inbox.ids(), (std::vector<std::string>{"r1", "r3", "r1"}));
}

// Row: position -> content filter on the type's x and y fields.
TEST_F(DataPlaneTest, PositionBecomesAContentFilter) {
  auto w = writer(10, 30.0, 10.0);
  Inbox inbox;
  auto r = reader(q("ROBOT_POSE,ANY,ANY,[0:2,-1:1],ANY,ANY,20s"), 10.0, inbox);  // RELIABLE, as above
  ASSERT_TRUE(wait_until([&] { return w->matched_readers() == 1 && r->matched_writers() == 1; }));
  const std::vector<std::pair<double, double>> points{{1, 0}, {3, 0}, {1.5, 0.5}, {1, -2}, {0, 1}};
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_TRUE(w->write(pose_sample("p" + std::to_string(i), points[i].first, points[i].second, 1.0)).ok());
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 3; }));
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(inbox.ids(), (std::vector<std::string>{"p0", "p2", "p4"}));
}

// Row: a rate below the producer's -> downsampling in our code (Fast DDS has no TIME_BASED_FILTER).
TEST_F(DataPlaneTest, SlowerConsumerIsDownsampled) {
  auto w = writer(10, 30.0, 50.0);
  Inbox inbox;
  auto r = reader(q("ROBOT_POSE,ANY,[0:-1s],ANY,10Hz,ANY,20s"), 50.0, inbox);
  ASSERT_TRUE(wait_until([&] { return w->matched_readers() == 1 && r->matched_writers() == 1; }));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(w->write(pose_sample("r1", i, 0, 0.02 * i)).ok());  // 1 s of 50 Hz stamps
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 9; }));
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(inbox.size(), 10u) << "one sample per 0.1 s of stamps";
}

// QoS can be overridden by a Fast DDS XML profile: here one that makes the reader volatile,
// so it does not get the history a deliberative query would.
TEST(DataPlaneProfiles, XmlProfileOverridesTheDerivedQos) {
  namespace fs = std::filesystem;
  const fs::path file = fs::temp_directory_path() / ("comutar_profiles_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(file) << R"(<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_reader profile_name="volatile_reader">
    <qos><durability><kind>VOLATILE</kind></durability><reliability><kind>RELIABLE</kind></reliability></qos>
  </data_reader>
</profiles>)";
  auto types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions o;
  o.domain_id = domain_for_this_test();
  o.profiles_file = file.string();
  auto producer = DataPlane::create(o, types);
  ASSERT_TRUE(producer.ok()) << producer.error().message();
  auto consumer = DataPlane::create(o, types);
  ASSERT_TRUE(consumer.ok());
  auto w = (*producer)->create_writer("rt/r1/p", "robot-pose", derive_writer_qos(10, 30, 10));
  ASSERT_TRUE(w.ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE((*w)->write(pose_sample("r1", i, 0, i)).ok());
  ConnectionQos qos = derive_reader_qos(q("ROBOT_POSE,ANY,[0:-10s],ANY,ANY,ANY,20s"), *types.find("robot-pose"), 10);
  ASSERT_EQ(qos.durability, Durability::kTransientLocal);
  qos.profile = "volatile_reader";
  Inbox inbox;
  auto r = (*consumer)->create_reader("rt/r1/p", "robot-pose", qos, inbox.events());
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_TRUE(wait_until([&] { return (*w)->matched_readers() == 1; }));
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(inbox.size(), 0u) << "the profile's VOLATILE wins";
  ASSERT_TRUE((*w)->write(pose_sample("r1", 9, 0, 9)).ok());
  EXPECT_TRUE(wait_until([&] { return inbox.size() == 1; }));
  qos.profile = "no_such_profile";
  EXPECT_FALSE((*consumer)->create_reader("rt/r1/p", "robot-pose", qos, {}).ok());
  fs::remove(file);
}

TEST_F(DataPlaneTest, RobotsJoiningAndLeavingAreEvents) {
  std::mutex m;
  std::vector<std::pair<PresenceChange, std::string>> events;
  consumer->on_presence([&](PresenceChange c, const RobotPresence& p) {
    std::lock_guard<std::mutex> lock(m);
    events.emplace_back(c, p.robot_id);
  });
  RobotPresence r1{"r1",
                   {{"laser", "read_laser", {"range-data"}, {}, {}},
                    {"haul", "transport", {}, {"transport"},
                     {ParamSpec::number("goal_x", 0.0, -10.0, 10.0, "m", ""), ParamSpec::flag("careful", false, "")}}},
                   {{"bandwidth", "bandwidth", 100.0}, {"position", "position", std::nullopt}},
                   "0.1.0"};
  ASSERT_TRUE(producer->announce(r1).ok());
  ASSERT_TRUE(wait_until([&] {
    std::lock_guard<std::mutex> lock(m);
    return !events.empty();
  }));
  auto seen = consumer->robots();
  auto it = std::find_if(seen.begin(), seen.end(), [](const RobotPresence& p) { return p.robot_id == "r1"; });
  ASSERT_NE(it, seen.end());
  ASSERT_EQ(it->actions.size(), 2u);
  EXPECT_EQ(it->actions[0].output_types, std::vector<std::string>{"range-data"});
  // What a task may set travels with the action that accomplishes it (the task service checks it).
  const auto& params = it->actions[1].task_params;
  ASSERT_EQ(params.size(), 2u);
  EXPECT_EQ(params[0].name, "goal_x");
  EXPECT_EQ(params[0].type, ParamType::kDouble);
  EXPECT_DOUBLE_EQ(*params[0].min, -10.0);
  EXPECT_DOUBLE_EQ(*params[0].max, 10.0);
  EXPECT_EQ(params[1].type, ParamType::kBool);
  EXPECT_FALSE(params[1].min.has_value());
  EXPECT_DOUBLE_EQ(*it->resources[0].capacity, 100.0);
  EXPECT_FALSE(it->resources[1].capacity.has_value());
  EXPECT_EQ(it->version, "0.1.0") << "the announcement says which comutar the robot runs";
  producer.reset();  // the robot goes away
  ASSERT_TRUE(wait_until([&] {
    std::lock_guard<std::mutex> lock(m);
    return events.size() >= 2;
  }, 8000ms));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(events[0], std::make_pair(PresenceChange::kJoined, std::string("r1")));
  EXPECT_EQ(events[1], std::make_pair(PresenceChange::kLeft, std::string("r1")));
}

// A listener cleared (on_auction({}): a robot's market, a test's peer, torn down) waits out a
// callback in flight, whichever thread runs it. Here it is the presence reader's: a bid that came
// before its robot's presence is held, and delivered once the presence is heard. ThreadSanitizer
// saw a peer destroyed under such a callback (the auction_dds tests, test/tsan).
TEST_F(DataPlaneTest, ClearingAListenerWaitsForACallbackThePresenceReaderRuns) {
  std::atomic<bool> entered{false}, left{false};
  consumer->on_auction([&](const AuctionMessage&) {
    entered = true;
    std::this_thread::sleep_for(500ms);
    left = true;
  });
  ASSERT_TRUE(wait_until([&] { return producer->auction_readers(AuctionTopic::kBids) >= 2; }, 10000ms));
  BidsMessage bid;
  bid.recipient = "consumer";
  bid.bidder = "r1";
  bid.auction_id = "consumer/1";
  bid.answers.push_back({"t1", BidsMessage::Answer::kBid, "haul", 2.0, {"r1/haul"}, true, ""});
  ASSERT_TRUE(producer->send_auction(bid).ok());
  std::this_thread::sleep_for(300ms);
  ASSERT_FALSE(entered) << "a bid from a robot not yet present is held";
  // Announced from a thread of its own: within one process the presence is delivered inside the
  // writer's call, on its thread, and so is the bid it releases.
  std::thread announcer([&] { EXPECT_TRUE(producer->announce(RobotPresence{"r1", {}, {}, "0.1.0"}).ok()); });
  const bool delivered = wait_until([&] { return entered.load(); }, 5000ms);
  consumer->on_auction({});
  EXPECT_TRUE(left) << "on_auction({}) returned while the old callback still ran";
  announcer.join();
  EXPECT_TRUE(delivered) << "the held bid is delivered once r1 is present";
}

// A peer that publishes another type under our topic's name: DDS never matches the two, the
// consumer receives nothing it cannot decode, and nothing breaks.
TEST_F(DataPlaneTest, PeerPublishingAnotherTypeOnOurTopicIsNeverDelivered) {
  auto w = producer->create_writer("rt/r1/laser/scan", "robot-pose", derive_writer_qos(10, 5, 10));
  ASSERT_TRUE(w.ok());
  Inbox inbox;
  ConnectionQos qos = derive_reader_qos(q("RANGE_DATA,ANY,[0:-1s],ANY,10Hz,ANY,20s"), *types.find("range-data"), 10);
  auto r = consumer->create_reader("rt/r1/laser/scan", "range-data", qos, inbox.events());
  ASSERT_TRUE(r.ok()) << r.error().message();
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE((*w)->write(pose_sample("r1", i, 0, 0.1 * i)).ok());
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ((*w)->matched_readers(), 0u);
  EXPECT_EQ((*r)->matched_writers(), 0u);
  EXPECT_EQ(inbox.size(), 0u);
}

// A short-lived client (`comutar task list`) torn down while a dispatcher's table pours in: its
// participant goes with a DDS thread inside the table's callback. Leaving only the listeners
// unset crashed such clients at exit under load (a callback read its freed channel); deleting
// each endpoint first waits for the callback, so twenty clients come and go cleanly.
TEST_F(DataPlaneTest, ATaskClientTornDownWhileTheTablePoursInEndsCleanly) {
  auto table = producer->tasks();
  ASSERT_TRUE(table.ok()) << table.error().message();
  std::atomic<bool> stop{false};
  std::thread pour([&] {
    TaskStatusMessage s;
    s.kind = "quick";
    s.dispatcher = "producer";
    for (int i = 0; !stop; ++i) {
      s.task_id = "t" + std::to_string(i % 400);
      s.progress = (i % 100) / 100.0;
      (void)(*table)->publish(s);
      if (i % 50 == 49) std::this_thread::sleep_for(1ms);
    }
  });
  for (int round = 0; round < 20; ++round) {
    DataPlaneOptions o;
    o.domain_id = domain_for_this_test();
    o.participant_name = "client" + std::to_string(round);
    auto plane = DataPlane::create(o, types);
    ASSERT_TRUE(plane.ok()) << plane.error().message();
    auto client = TaskClient::create(**plane, o.participant_name);
    ASSERT_TRUE(client.ok()) << client.error().message();
    std::atomic<int> heard{0};
    client->on_status([&](const TaskStatusMessage&) { ++heard; });
    ASSERT_TRUE(wait_until([&] { return heard.load() > 0; }, 10s)) << "round " << round;
    client->on_status({});
    plane->reset();  // the client's own table callback still set, as at a command's exit
  }
  stop = true;
  pour.join();
}

// Every type has a wire limit (dds/wire_limits.cpp): a sample past it is an error that gives the
// sizes, and is never sent; the next one that fits goes as usual.
TEST_F(DataPlaneTest, ASamplePastItsTypesWireLimitIsAnErrorAndNotSent) {
  Inbox inbox;
  auto w = writer(10, 5.0, 20.0);
  auto r = reader(q("ROBOT_POSE,ANY,[0:-1s],ANY,10Hz,ANY,20s"), 10.0, inbox);
  ASSERT_TRUE(w && r);
  ASSERT_TRUE(wait_until([&] { return r->matched_writers() == 1 && w->matched_readers() == 1; }, 10s));
  const Status big = w->write(pose_sample(std::string(2000, 'r'), 1, 2, 0.1));
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message().find("samples are at most 1024 bytes"), std::string::npos) << big.error().message();
  EXPECT_NE(big.error().message().find("rt/r1/localize/pose"), std::string::npos) << big.error().message();
  ASSERT_TRUE(w->write(pose_sample("r1", 3, 4, 0.2)).ok());
  ASSERT_TRUE(wait_until([&] { return inbox.size() >= 1; }, 10s));
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(inbox.ids(), std::vector<std::string>{"r1"});
}

TEST_F(DataPlaneTest, BadInputsAreClearErrors) {
  ConnectionQos qos;
  auto unknown = consumer->create_reader("rt/x", "temperature", qos, {});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message().find("unknown information type 'temperature'"), std::string::npos);
  types.add({"channel-report", "", "comutar::msg::dds_::ChannelReport_", 8}).ok();
  auto unbound = consumer->create_writer("rt/x", "channel-report", qos);
  ASSERT_FALSE(unbound.ok());
  EXPECT_NE(unbound.error().message().find("no DDS binding"), std::string::npos);
  qos.filter_expression = "no_such_field = %0";
  qos.filter_parameters = {"'r1'"};
  auto bad_filter = consumer->create_reader("rt/x", "robot-pose", qos, {});
  ASSERT_FALSE(bad_filter.ok());
  EXPECT_NE(bad_filter.error().message().find("content filter"), std::string::npos);
  auto wrong_sample = producer->create_writer("rt/y", "robot-pose", ConnectionQos{});
  ASSERT_TRUE(wrong_sample.ok());
  EXPECT_FALSE((*wrong_sample)->write(Sample::of(Obstacles{}, 0)).ok());
  DataPlaneOptions o;
  o.domain_id = 500;
  EXPECT_FALSE(DataPlane::create(o, types).ok());
  o.domain_id = 0;
  o.profiles_file = "/nonexistent/profiles.xml";
  auto no_file = DataPlane::create(o, types);
  ASSERT_FALSE(no_file.ok());
  EXPECT_NE(no_file.error().message().find("/nonexistent/profiles.xml"), std::string::npos);
}

}  // namespace
}  // namespace comutar
