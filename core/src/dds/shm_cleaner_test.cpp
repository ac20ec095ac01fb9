#include "dds/shm_cleaner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>

#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>

#include "dataplane/data_plane.hpp"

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
  for (const char* f : {"fastrtps_0123456789abcdef_el", "fastrtps_port7411_el", "fastrtps_aaaaaaaaaaaaaaaa_el"}) age(dir / f);
  const int held = ::open((dir / "fastrtps_aaaaaaaaaaaaaaaa_el").c_str(), O_WRONLY);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX), 0);

  const ShmCleaned cleaned = clean_stale_shm(dir);
  ::close(held);
  EXPECT_EQ(cleaned.segments, 2u);
  EXPECT_EQ(cleaned.bytes, 1532u);
  for (const char* gone : {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7411",
                           "fastrtps_port7411_el", "sem.fastrtps_port7411_mutex"}) {
    EXPECT_FALSE(fs::exists(dir / gone)) << gone;
  }
  for (const char* kept : {"fastrtps_aaaaaaaaaaaaaaaa", "fastrtps_aaaaaaaaaaaaaaaa_el", "fastrtps_bbbbbbbbbbbbbbbb",
                           "fastrtps_bbbbbbbbbbbbbbbb_el", "notes.txt"}) {
    EXPECT_TRUE(fs::exists(dir / kept)) << kept;
  }
  fs::remove_all(dir);
}

// The fault itself: a participant's process SIGKILLed leaves its segments; they are removed,
// and a live participant's are not.
TEST(ShmCleaner, AKilledParticipantsSegmentsGoAndALiveOnesStay) {
  const auto types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions o;
  o.domain_id = 205;  // no fixed test uses it
  auto live = DataPlane::create(o, types);
  ASSERT_TRUE(live.ok()) << live.error().message();
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const std::set<std::string> before = fastrtps_files();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto plane = DataPlane::create(o, types);
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  std::set<std::string> left;
  for (const std::string& f : fastrtps_files()) {
    if (before.count(f) == 0 && f.size() > 3 && f.compare(f.size() - 3, 3, "_el") == 0) left.insert(f);
  }
  ASSERT_FALSE(left.empty()) << "the killed participant left no segment: nothing to clean";
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  (void)clean_stale_shm("/dev/shm", std::chrono::seconds(1));
  const std::set<std::string> after = fastrtps_files();
  for (const std::string& f : left) EXPECT_EQ(after.count(f), 0u) << f << " is still there";
  // The live participant still works: its own segments were held.
  auto again = DataPlane::create(o, types);
  EXPECT_TRUE(again.ok());
}

}  // namespace
}  // namespace comutar::dds
