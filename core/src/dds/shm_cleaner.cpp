#include "dds/shm_cleaner.hpp"

#include <fcntl.h>
#include <sys/file.h>

#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

namespace comutar::dds {

namespace {

namespace fs = std::filesystem;

// True when nobody holds the lock file: we could take it.
bool unlocked(const fs::path& lock) {
  const int fd = ::open(lock.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);  // releases it
  return free;
}

std::uintmax_t remove_counted(const fs::path& file) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  return fs::remove(file, ec) && !ec ? size : 0;
}

// The files of `dir` that a running process has mapped, from every /proc/<pid>/maps this
// process may read. Those it may not read are other users' processes, which cannot write into
// files Fast DDS created 0644 for this user (nor can a container's init, which maps none).
std::set<std::string> mapped_files(const fs::path& dir) {
  std::set<std::string> out;
  const std::string prefix = dir.string() + "/";
  std::error_code ec;
  for (const auto& proc : fs::directory_iterator("/proc", ec)) {
    const std::string pid = proc.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream maps(proc.path() / "maps");
    if (!maps) continue;
    for (std::string line; std::getline(maps, line);) {
      const auto at = line.find(prefix);
      if (at == std::string::npos || line.find(" (deleted)", at) != std::string::npos) continue;
      out.insert(fs::path(line.substr(at)).filename().string());
    }
  }
  return out;
}

}  // namespace

ShmCleaned clean_stale_shm(const fs::path& dir, std::chrono::seconds min_age) {
  static const std::regex segment_lock("^fastrtps_[0-9a-z]{16}_el$");
  static const std::regex port_lock("^fastrtps_port[0-9]{1,5}_el$");
  static const std::regex port("^fastrtps_port[0-9]{1,5}$");
  static const std::regex data_sharing("^fast_datasharing_[0-9a-f.]+_[0-9a-f.]+$");
  ShmCleaned out;
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  std::vector<fs::path> locks;
  std::vector<fs::path> unlocked_files;  // files Fast DDS keeps no lock file for
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, segment_lock) || std::regex_match(name, port_lock)) locks.push_back(entry.path());
    if (std::regex_match(name, data_sharing)) unlocked_files.push_back(entry.path());
    if (std::regex_match(name, port) && !fs::exists(dir / (name + "_el"), ec) && !fs::exists(dir / (name + "_sl"), ec)) {
      unlocked_files.push_back(entry.path());  // a port its owner left (it ended while a peer that died mapped it)
    }
  }
  const std::set<std::string> mapped = mapped_files(dir);
  const auto young = [&](const fs::path& f) {
    const auto written = fs::last_write_time(f, ec);
    return ec || now - written < min_age;
  };
  for (const fs::path& lock : locks) {
    if (young(lock) || !unlocked(lock)) continue;
    const std::string name = lock.filename().string();
    const std::string segment = name.substr(0, name.size() - 3);
    // A dead process's port that live peers still map stays: Fast DDS 2.9 would give its number
    // to the next participant, and the peers would go on writing into the old segment
    // (eProsima/Fast-DDS#5053); choose_participant_id() keeps new participants off it.
    if (segment.rfind("fastrtps_port", 0) == 0 && mapped.count(segment) != 0) {
      ++out.ports_kept;
      continue;
    }
    out.bytes += remove_counted(dir / segment);
    if (segment.rfind("fastrtps_port", 0) == 0) out.bytes += remove_counted(dir / ("sem." + segment + "_mutex"));
    (void)remove_counted(lock);
    ++out.segments;
  }
  // Without a lock file, nobody's once nobody maps it: a data-sharing pool whose writer was
  // killed, a port whose owner ended while a killed peer still counted as its user.
  for (const fs::path& file : unlocked_files) {
    const std::string name = file.filename().string();
    if (young(file) || mapped.count(name) != 0) continue;
    out.bytes += remove_counted(file);
    if (name.rfind("fastrtps_port", 0) == 0) out.bytes += remove_counted(dir / ("sem." + name + "_mutex"));
    ++out.segments;
  }
  return out;
}

}  // namespace comutar::dds
