// Interoperability with another vendor's DDS: an independent Cyclone DDS program built from
// comutar's IDL receives and decodes what comutar publishes, and its samples reach a comutar
// consumer, through discovery on the same domain, with the QoS comutar derives.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include "comutar/types.hpp"
#include "dataplane/connection_qos.hpp"
#include "dataplane/data_plane.hpp"
#include "dispatch/dispatcher.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using namespace std::chrono_literals;

int domain_for_this_test() { return test::unique_domain(200, 204); }  // no fixed test uses them

struct Child {
  int code = -1;
  std::string out;
};

Child run(const std::string& args) {
  Child c;
  FILE* p = popen((std::string(CYCLONE_PEER) + " " + args + " 2>&1").c_str(), "r");
  if (p == nullptr) return c;
  std::array<char, 512> buf{};
  while (fgets(buf.data(), buf.size(), p) != nullptr) c.out += buf.data();
  const int status = pclose(p);
  c.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return c;
}

TEST(CycloneInterop, CycloneReceivesAndDecodesWhatComutarPublishes) {
  const int domain = domain_for_this_test();
  auto types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions options;
  options.domain_id = domain;
  options.participant_name = "comutar-producer";
  auto plane = DataPlane::create(options, types);
  ASSERT_TRUE(plane.ok()) << plane.error().message();
  auto writer = (*plane)->create_writer("rt/interop/pose", "robot-pose", derive_writer_qos(10, 5.0, 20.0));
  ASSERT_TRUE(writer.ok()) << writer.error().message();

  std::atomic<bool> done{false};
  std::thread publisher([&] {
    for (int i = 0; !done && i < 600; ++i) {  // at most 30 s
      RobotPose p;
      p.robot_id = "r1";
      p.frame_id = "map";
      p.pose = {1.5, -0.25, 0.125};
      p.stamp = 0.05 * i;
      if ((*writer)->matched_readers() > 0) (void)(*writer)->write(Sample::of(p, p.stamp));
      std::this_thread::sleep_for(50ms);
    }
  });
  Child peer = run("sub " + std::to_string(domain) + " rt/interop/pose 5 20");
  done = true;
  publisher.join();
  EXPECT_EQ(peer.code, 0) << peer.out;
  EXPECT_NE(peer.out.find("received r1 1.500 -0.250 0.125 frame=map"), std::string::npos) << peer.out;
}

TEST(CycloneInterop, ComutarConsumerReceivesWhatCyclonePublishes) {
  const int domain = domain_for_this_test();
  auto types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions options;
  options.domain_id = domain;
  options.participant_name = "comutar-consumer";
  auto plane = DataPlane::create(options, types);
  ASSERT_TRUE(plane.ok()) << plane.error().message();
  std::mutex m;
  std::vector<RobotPose> got;
  std::vector<std::string> errors;
  ReaderEvents events;
  events.on_sample = [&](const Sample& s) {
    std::lock_guard<std::mutex> lock(m);
    got.push_back(*s.get<RobotPose>());
  };
  events.on_error = [&](const std::string& e) {
    std::lock_guard<std::mutex> lock(m);
    errors.push_back(e);
  };
  // A reactive query: BEST_EFFORT, VOLATILE, DEADLINE 0.2 s, which the Cyclone writer satisfies.
  auto query = parse_query("ROBOT_POSE,cyclone,[0:-1s],ANY,10Hz,ANY,20s").value();
  auto reader = (*plane)->create_reader("rt/interop/pose2", "robot-pose",
                                        derive_reader_qos(query, *types.find("robot-pose"), 20.0), events);
  ASSERT_TRUE(reader.ok()) << reader.error().message();
  Child peer = run("pub " + std::to_string(domain) + " rt/interop/pose2 5 100");
  ASSERT_EQ(peer.code, 0) << peer.out;
  const auto end = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < end) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (got.size() >= 5) break;
    }
    std::this_thread::sleep_for(10ms);
  }
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GE(got.size(), 4u) << "errors: " << (errors.empty() ? "none" : errors[0]);
  EXPECT_EQ(got.back().robot_id, "cyclone");
  EXPECT_EQ(got.back().frame_id, "map");
  EXPECT_DOUBLE_EQ(got.back().pose.y, -2.0);
  EXPECT_DOUBLE_EQ(got.back().covariance[0], 0.25);
  EXPECT_GT(got.back().pose.x, got.front().pose.x);
}

// The task service to any DDS program: a Cyclone program built from idl/comutar/msg/Dispatch.idl submits
// a task (stored, acknowledged), is refused with the JSON path for a bad one (nothing stored),
// and reads the task table as a late joiner.
TEST(CycloneInterop, ACycloneProgramSubmitsTasksAndReadsTheTaskTable) {
  const int domain = domain_for_this_test();
  auto types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions options;
  options.domain_id = domain;
  options.participant_name = "comutar-dispatcher";
  auto plane = DataPlane::create(options, types);
  ASSERT_TRUE(plane.ok()) << plane.error().message();
  const auto file = std::filesystem::temp_directory_path() / ("comutar_interop_" + std::to_string(::getpid()) + ".db");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  auto store = TaskStore::open(file);
  ASSERT_TRUE(store.ok()) << store.error().message();
  auto dispatcher = Dispatcher::open(**plane, std::move(*store), DispatcherOptions{});
  ASSERT_TRUE(dispatcher.ok()) << dispatcher.error().message();
  std::atomic<bool> stop{false};
  std::thread loop([&] { (void)(*dispatcher)->run(stop); });
  const std::string d = std::to_string(domain);
  const Child ok = run("submit " + d + " quick '{\"ticks\": 3}' 15");
  const Child bad = run("submit " + d + " '' '{}' 15");
  const auto table = (*dispatcher)->table();
  const Child late = run("table " + d + " 1 10");
  stop = true;
  loop.join();
  dispatcher->reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("accepted task-1 by dispatcher"), std::string::npos) << ok.out;
  EXPECT_EQ(bad.code, 0) << bad.out;
  EXPECT_NE(bad.out.find("refused /kind: must not be empty"), std::string::npos) << bad.out;
  ASSERT_EQ(table.size(), 1u) << "the refused task is not stored";
  EXPECT_EQ(table[0].kind, "quick");
  EXPECT_EQ(late.code, 0) << late.out;
  EXPECT_NE(late.out.find("task task-1 quick"), std::string::npos) << late.out;
}

// The simulator's clock on the wire as ROS 2 has it: a reader written from ROS 2's message
// definition (rclcpp's QoS) reads what a comutar participant publishes on rt/clock.
TEST(CycloneInterop, ARos2ClockReaderReadsTheSimulatorsClock) {
  const int domain = domain_for_this_test();
  auto types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions options;
  options.domain_id = domain;
  options.participant_name = "comutar_sim";
  auto plane = DataPlane::create(options, types);
  ASSERT_TRUE(plane.ok()) << plane.error().message();
  auto clock = (*plane)->clock();
  ASSERT_TRUE(clock.ok()) << clock.error().message();
  std::atomic<bool> stop{false};
  std::thread ticks([&] {
    while (!stop) {
      (void)(*clock)->publish(12.25);
      std::this_thread::sleep_for(10ms);
    }
  });
  const Child peer = run("clock " + std::to_string(domain) + " 3 10");
  stop = true;
  ticks.join();
  EXPECT_EQ(peer.code, 0) << peer.out;
  EXPECT_NE(peer.out.find("clock 12.250000000"), std::string::npos) << peer.out;
}

// And the other way: a dispatcher with sim_clock runs on a ROS 2 simulator's rt/clock.
TEST(CycloneInterop, ADispatcherRunsOnARos2SimulatorsClock) {
  const int domain = domain_for_this_test();
  auto types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions options;
  options.domain_id = domain;
  options.participant_name = "comutar-dispatcher";
  auto plane = DataPlane::create(options, types);
  ASSERT_TRUE(plane.ok()) << plane.error().message();
  const auto file = std::filesystem::temp_directory_path() / ("comutar_clock_" + std::to_string(::getpid()) + ".db");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  auto store = TaskStore::open(file);
  ASSERT_TRUE(store.ok()) << store.error().message();
  DispatcherOptions o;
  o.sim_clock = true;
  auto dispatcher = Dispatcher::open(**plane, std::move(*store), o);
  ASSERT_TRUE(dispatcher.ok()) << dispatcher.error().message();
  const double before = (*dispatcher)->now();
  const Child sim = run("tick " + std::to_string(domain) + " 40.0 100");  // 40.0 to 49.9 s over 2 s
  const double after = (*dispatcher)->now();
  dispatcher->reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  EXPECT_EQ(sim.code, 0) << sim.out;
  EXPECT_EQ(before, 0.0) << "no clock heard yet: mission time 0";
  EXPECT_GE(after, 40.0) << "the dispatcher's time is the simulator's";
  EXPECT_LE(after, 49.9 + 1e-6);
}

}  // namespace
}  // namespace comutar
