#include "dds/shm_cleaner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/wait.h>

#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>

#include "dataplane/data_plane.hpp"
#include "dds/participant_qos.hpp"

namespace comutar::dds {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& p, std::size_t bytes) { std::ofstream(p) << std::string(bytes, 'x'); }
void age(const fs::path& p) { fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::minutes(1)); }

std::set<std::string> fastrtps_files() {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0) out.insert(name);
  }
  return out;
}

// The /dev/shm/fastrtps_* segments process `pid` maps.
std::set<std::string> mapped_by(const std::string& pid) {
  std::set<std::string> out;
  std::ifstream maps("/proc/" + pid + "/maps");
  for (std::string line; std::getline(maps, line);) {
    const auto at = line.find("/dev/shm/fastrtps_");
    if (at != std::string::npos) out.insert(line.substr(at + 9));
  }
  return out;
}

TEST(ShmCleaner, RemovesWhatNobodyHoldsAndSparesTheRest) {
  const fs::path dir = fs::temp_directory_path() / ("comutar_shm_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A killed process's segment, and its port with the port's mutex: nobody holds their locks.
  write(dir / "fastrtps_0123456789abcdef", 1000);
  write(dir / "fastrtps_0123456789abcdef_el", 0);
  write(dir / "fastrtps_port7411", 500);
  write(dir / "fastrtps_port7411_el", 0);
  write(dir / "sem.fastrtps_port7411_mutex", 32);
  // A live process's: its lock is held.
  write(dir / "fastrtps_aaaaaaaaaaaaaaaa", 1000);
  write(dir / "fastrtps_aaaaaaaaaaaaaaaa_el", 0);
  // Just created (its owner may not have locked it yet), and somebody else's file.
  write(dir / "fastrtps_bbbbbbbbbbbbbbbb", 1000);
  write(dir / "fastrtps_bbbbbbbbbbbbbbbb_el", 0);
  write(dir / "notes.txt", 10);
  // A dead process's port that a live one (this test) still maps: it stays, a tombstone.
  write(dir / "fastrtps_port7413", 500);
  write(dir / "fastrtps_port7413_el", 0);
  const int port_fd = ::open((dir / "fastrtps_port7413").c_str(), O_RDWR);
  ASSERT_GE(port_fd, 0);
  void* mapped = ::mmap(nullptr, 500, PROT_READ | PROT_WRITE, MAP_SHARED, port_fd, 0);
  ASSERT_NE(mapped, MAP_FAILED);
  // No lock file at all: a killed writer's data-sharing pool and a port left behind go unless
  // mapped; the multicast port (shared lock, "_sl") is not this rule's.
  write(dir / "fast_datasharing_01.0f.78.fd.03.64.75.19.00.00.00.00_0.0.22.4", 300);
  write(dir / "fastrtps_port7415", 200);
  write(dir / "sem.fastrtps_port7415_mutex", 32);
  write(dir / "fastrtps_port7400", 100);
  write(dir / "fastrtps_port7400_sl", 0);
  for (const char* f : {"fastrtps_0123456789abcdef_el", "fastrtps_port7411_el", "fastrtps_aaaaaaaaaaaaaaaa_el",
                        "fastrtps_port7413_el", "fast_datasharing_01.0f.78.fd.03.64.75.19.00.00.00.00_0.0.22.4",
                        "fastrtps_port7415", "fastrtps_port7400"}) {
    age(dir / f);
  }
  const int held = ::open((dir / "fastrtps_aaaaaaaaaaaaaaaa_el").c_str(), O_WRONLY);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX), 0);

  const ShmCleaned cleaned = clean_stale_shm(dir);
  ::close(held);
  ::munmap(mapped, 500);
  ::close(port_fd);
  EXPECT_EQ(cleaned.segments, 4u);
  EXPECT_EQ(cleaned.bytes, 1532u + 300u + 232u);
  EXPECT_EQ(cleaned.ports_kept, 1u);
  for (const char* gone : {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7411",
                           "fastrtps_port7411_el", "sem.fastrtps_port7411_mutex",
                           "fast_datasharing_01.0f.78.fd.03.64.75.19.00.00.00.00_0.0.22.4", "fastrtps_port7415",
                           "sem.fastrtps_port7415_mutex"}) {
    EXPECT_FALSE(fs::exists(dir / gone)) << gone;
  }
  for (const char* kept : {"fastrtps_aaaaaaaaaaaaaaaa", "fastrtps_aaaaaaaaaaaaaaaa_el", "fastrtps_bbbbbbbbbbbbbbbb",
                           "fastrtps_bbbbbbbbbbbbbbbb_el", "notes.txt", "fastrtps_port7413", "fastrtps_port7400"}) {
    EXPECT_TRUE(fs::exists(dir / kept)) << kept;
  }
  fs::remove_all(dir);
}

// The fault itself: a participant's process SIGKILLed leaves its segments. Its data segments
// are removed; its ports, which the live participant here has mapped (it wrote to them), stay,
// and the next participant takes other numbers: reusing them, Fast DDS 2.9 would reset the port
// and this live participant would write into the old one (eProsima/Fast-DDS#5053).
TEST(ShmCleaner, AKilledParticipantsSegmentsGoItsMappedPortsStayAndAreNotReused) {
  const auto types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions o;
  o.domain_id = 205;  // no fixed test uses it
  auto live = DataPlane::create(o, types);
  ASSERT_TRUE(live.ok()) << live.error().message();
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const std::set<std::string> before = fastrtps_files();
  const fs::path list = fs::temp_directory_path() / ("comutar_shm_child_" + std::to_string(::getpid()));
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto plane = DataPlane::create(o, types);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    {
      std::ofstream out(list);
      for (const std::string& f : mapped_by("self")) out << f << "\n";
    }
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  // What the killed participant made: the segments it mapped that were not there before it
  // (other tests' participants may come and go meanwhile, on other domains).
  std::set<std::string> left;
  const std::set<std::string> now = fastrtps_files();
  std::ifstream in(list);
  for (std::string f; std::getline(in, f);) {
    if (before.count(f + "_el") == 0 && now.count(f + "_el") != 0) left.insert(f + "_el");
  }
  fs::remove(list);
  ASSERT_FALSE(left.empty()) << "the killed participant left no segment: nothing to clean";
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const ShmCleaned cleaned = clean_stale_shm("/dev/shm", std::chrono::seconds(1));
  const std::set<std::string> after = fastrtps_files();
  std::set<std::string> kept_ports;
  for (const std::string& f : left) {
    if (f.rfind("fastrtps_port", 0) == 0 && after.count(f) != 0) {
      kept_ports.insert(f.substr(0, f.size() - 3));
    } else {
      EXPECT_EQ(after.count(f), 0u) << f << " is still there";
    }
  }
  EXPECT_GE(cleaned.ports_kept, kept_ports.size());  // other dead processes' too, maybe
  ASSERT_FALSE(kept_ports.empty()) << "the live participant wrote to none of the killed one's ports";
  // The next participant: it works, and none of its ports is a number the killed one had.
  auto again = DataPlane::create(o, types);
  ASSERT_TRUE(again.ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  for (const std::string& f : fastrtps_files()) {
    if (after.count(f) != 0 || f.rfind("fastrtps_port", 0) != 0) continue;
    EXPECT_EQ(kept_ports.count(f.substr(0, f.find("_el"))), 0u) << f << " reuses a killed participant's port";
  }
}

TEST(ShmCleaner, AParticipantIdIsChosenOffEveryPortFileThere) {
  const fs::path dir = fs::temp_directory_path() / ("comutar_ports_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int base = 7400 + 250 * 5;  // domain 5
  write(dir / ("fastrtps_port" + std::to_string(base + 10)), 1);  // id 0: its metatraffic port
  write(dir / ("fastrtps_port" + std::to_string(base + 13)), 1);  // id 1: its user port
  eprosima::fastdds::dds::DomainParticipantQos q;
  EXPECT_EQ(choose_participant_id(5, q, dir), 2);
  EXPECT_EQ(q.wire_protocol().participant_id, 2);
  // The user's own id, or no shared memory: left alone.
  eprosima::fastdds::dds::DomainParticipantQos mine;
  mine.wire_protocol().participant_id = 7;
  EXPECT_EQ(choose_participant_id(5, mine, dir), -1);
  EXPECT_EQ(mine.wire_protocol().participant_id, 7);
  eprosima::fastdds::dds::DomainParticipantQos udp;
  apply_transport(DataPlaneOptions::Transport::kUdp, udp);
  EXPECT_EQ(choose_participant_id(5, udp, dir), -1);
  EXPECT_EQ(udp.wire_protocol().participant_id, -1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace comutar::dds
