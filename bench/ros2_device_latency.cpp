// What the ROS 2 device path adds to a control tick (docs/ros2.md), measured against in-process
// devices in the same run, on the same robot (localize + transport, driving to its producer with
// the dynamic window and FCL checks on):
//   in-process: the odometry is read from an in-process source, the tick runs, the drive is
//               called: the time from the tick's start to the drive command;
//   ros2:       a base participant publishes nav_msgs/Odometry stamped t; the robot's participant
//               (Ros2Devices) hears it, runs the same tick at t, and its drive writes
//               geometry_msgs/Twist; the base hears it: the time from the odometry's write to
//               the Twist's arrival (two DDS hops and the tick). Both participants are in this
//               process, with Fast DDS's intra-process delivery off (a profile written here), so
//               samples go through the transport as between two processes; --intraprocess
//               keeps it on (what two participants in one process get by default).
// Prints p50 and p99 of each, the added latency (ros2 - in-process) and the ratio, per round.
//   ros2_device_latency [--ticks N] [--rounds R] [--domain D] [--intraprocess]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "auction_instances.hpp"
#include "dataplane/data_plane.hpp"
#include "dataplane/ros2_messages.hpp"
#include "manifest/manifest.hpp"
#include "plugin/plugin_loader.hpp"
#include "ros2/ros2_devices.hpp"
#include "ros2/ros2_topics.hpp"

namespace {

using namespace comutar;
using SteadyClock = std::chrono::steady_clock;

constexpr const char* kManifest = R"({"id": "r1", "resources": {"cpu": {"capacity": 1}, "bandwidth": {"capacity": 100}, "position": {}},
  "plugins": ["comutar_localize", "comutar_transport"],
  "actions": [{"name": "localize", "action": "localize"},
              {"name": "transport", "action": "transport",
               "params": {"producer_x": 5, "producer_y": 0, "consumer_x": -5, "consumer_y": 0, "trips": 10}}]})";

double seconds_since(SteadyClock::time_point t0) { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); }

struct Percentiles {
  double p50_us = 0, p99_us = 0;
};
Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  p.p50_us = v[v.size() / 2] * 1e6;
  p.p99_us = v[std::min(v.size() - 1, v.size() * 99 / 100)] * 1e6;
  return p;
}

class RecordingDrive final : public VelocityActuator {
 public:
  void command(double, double) override { at = SteadyClock::now(); }
  SteadyClock::time_point at{};
};

std::unique_ptr<Robot> compose(const Catalog& catalog, bench::NoDirectory& dir, Devices devices) {
  auto m = parse_robot_manifest(kManifest);
  auto r = Robot::compose(*m.value, catalog, dir, devices);
  if (!r) {
    std::fprintf(stderr, "cannot compose: %s\n", r.error().message().c_str());
    std::exit(1);
  }
  MotionSettings motion;
  motion.footprint_radius = 0.2;
  motion.map.push_back({ObstacleShape::Kind::kCircle, 2.0, 1.0, 0.3, 0, 0, 0});
  (*r)->enable_motion(motion);
  return std::move(*r);
}

// Ticks at t = 0.1 k (one control period each), the odometry and drive in this process.
std::vector<double> in_process(const Catalog& catalog, int ticks) {
  bench::NoDirectory dir;
  bench::FixedOdometry odometry({0, 0, 0});
  RecordingDrive drive;
  auto robot = compose(catalog, dir, Devices{nullptr, &odometry, &drive});
  if (Status s = robot->activate("transport", 0.0); !s.ok()) {
    std::fprintf(stderr, "cannot activate: %s\n", s.message().c_str());
    std::exit(1);
  }
  std::vector<double> out;
  for (int k = 1; k <= ticks; ++k) {
    const auto t0 = SteadyClock::now();
    robot->step(0.1 * k);
    if (drive.at >= t0) out.push_back(std::chrono::duration<double>(drive.at - t0).count());
  }
  robot->shutdown(0.1 * ticks + 1);
  return out;
}

// The same ticks, each started by odometry from a base participant, answered by a Twist to it.
std::vector<double> over_ros2(const Catalog& catalog, int ticks, int domain) {
  DataPlaneOptions o;
  o.domain_id = domain;
  o.participant_name = "base";
  auto base = DataPlane::create(o, catalog.types());
  o.participant_name = "r1";
  auto plane = DataPlane::create(o, catalog.types());
  if (!base || !plane) {
    std::fprintf(stderr, "cannot create participants\n");
    std::exit(1);
  }
  std::mutex m;
  std::condition_variable cv;
  std::size_t twists = 0;
  ReaderEvents ev;
  ev.on_sample = [&](const Sample&) {
    std::lock_guard<std::mutex> lock(m);
    ++twists;
    cv.notify_all();
  };
  auto cmd = (*base)->create_reader(ros2::topic("r1", "cmd_vel"), std::string(InformationTypeOf<ros2::Twist>::name),
                                    ros2::command_qos(), ev);
  auto odom = (*base)->create_writer(ros2::topic("r1", "odom"), std::string(InformationTypeOf<ros2::Odometry>::name),
                                     ros2::sensor_qos());
  std::atomic<double> now{0.0};
  ros2::DeviceOptions d;
  d.robot = "r1";
  d.stale_after = 1e9;  // the base writes only when asked to: staleness is not measured here
  auto devices = ros2::Ros2Devices::create(**plane, d, [&now] { return now.load(); });
  if (!cmd || !odom || !devices) {
    std::fprintf(stderr, "cannot create the device topics\n");
    std::exit(1);
  }
  bench::NoDirectory dir;
  auto robot = compose(catalog, dir, (*devices)->devices());
  const auto matched = SteadyClock::now();
  while (((*odom)->matched_readers() == 0 || !(*devices)->commands_matched()) && seconds_since(matched) < 10) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::vector<double> out;
  int lost = 0;  // best-effort odometry that never came (its tick is not measured)
  bool active = false;
  for (int k = 1; k <= ticks + 5; ++k) {  // the first ticks are a warm-up, not recorded
    const double t = 0.1 * k;
    ros2::Odometry pose;
    pose.stamp = t;
    std::size_t before = 0;
    {
      std::lock_guard<std::mutex> lock(m);
      before = twists;
    }
    const auto t0 = SteadyClock::now();
    (void)(*odom)->write(Sample::of(pose, t));
    // The robot's loop: the tick at t runs once odometry stamped t has come.
    // (Stamps travel in nanoseconds: 0.1 k comes back within 1 ns of it.)
    bool heard = false;
    while (!(heard = (*devices)->devices().odometry->pose(t).value_or(RobotPose{}).stamp > t - 1e-6) &&
           seconds_since(t0) < 1.0) {
      std::this_thread::yield();
    }
    if (!heard) ++lost;
    now = t;
    if (!active) active = robot->activate("transport", t).ok();
    (void)(*devices)->odometry_stale(t);
    robot->step(t);
    std::unique_lock<std::mutex> lock(m);
    const bool came = cv.wait_for(lock, std::chrono::seconds(1), [&] { return twists > before; });
    if (heard && came && k > 5) out.push_back(seconds_since(t0));
  }
  robot->shutdown(0.1 * (ticks + 6));
  if (lost > 0) std::printf("       (%d odometry samples lost, their ticks not measured)\n", lost);
  return out;
}

}  // namespace

// Fast DDS's intra-process delivery off, through the profiles file it reads at start.
void without_intraprocess_delivery() {
  const auto file = std::filesystem::temp_directory_path() / "comutar_bench_no_intraprocess.xml";
  std::ofstream(file) << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                         "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
                         "  <library_settings><intraprocess_delivery>OFF</intraprocess_delivery></library_settings>\n"
                         "</dds>\n";
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", file.c_str(), 1);
}

int main(int argc, char** argv) {
  int ticks = 500, rounds = 3, domain = 95;
  bool intraprocess = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--intraprocess")) intraprocess = true;
  }
  if (!intraprocess && std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) without_intraprocess_delivery();
  std::printf("Fast DDS intra-process delivery: %s\n", intraprocess ? "on (--intraprocess)" : "off");
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--ticks")) ticks = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--rounds")) rounds = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--domain")) domain = std::atoi(argv[i + 1]);
  }
  Catalog catalog;
  PluginLoader loader(catalog);
  loader.add_search_path(COMUTAR_PLUGIN_DIR);
  for (const char* p : {"comutar_localize", "comutar_transport"}) {
    if (auto info = loader.load(p); !info) {
      std::fprintf(stderr, "cannot load %s: %s\n", p, info.error().message().c_str());
      return 1;
    }
  }
  std::printf("%-6s %-11s %10s %10s %8s\n", "round", "path", "p50 (us)", "p99 (us)", "ticks");
  std::vector<double> added, ratio;
  for (int r = 1; r <= rounds; ++r) {
    const auto local = in_process(catalog, ticks);
    const auto wire = over_ros2(catalog, ticks, domain);
    const Percentiles a = percentiles(local), b = percentiles(wire);
    std::printf("%-6d %-11s %10.1f %10.1f %8zu\n", r, "in-process", a.p50_us, a.p99_us, local.size());
    std::printf("%-6d %-11s %10.1f %10.1f %8zu\n", r, "ros2", b.p50_us, b.p99_us, wire.size());
    if (local.empty() || wire.size() < static_cast<std::size_t>(ticks) / 2) {
      std::fprintf(stderr, "round %d: too few ticks measured (%zu in-process, %zu ros2)\n", r, local.size(), wire.size());
      return 1;
    }
    added.push_back(b.p50_us - a.p50_us);
    ratio.push_back(b.p50_us / a.p50_us);
  }
  std::sort(added.begin(), added.end());
  std::sort(ratio.begin(), ratio.end());
  std::printf("median over %d rounds: the ROS 2 device path adds %.1f us per tick (p50), %.2fx the in-process tick\n",
              rounds, added[added.size() / 2], ratio[ratio.size() / 2]);
  return 0;
}
