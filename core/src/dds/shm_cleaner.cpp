#include "dds/shm_cleaner.hpp"

#include <fcntl.h>
#include <sys/file.h>

#include <regex>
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

}  // namespace

ShmCleaned clean_stale_shm(const fs::path& dir, std::chrono::seconds min_age) {
  static const std::regex segment_lock("^fastrtps_[0-9a-z]{16}_el$");
  static const std::regex port_lock("^fastrtps_port[0-9]{1,5}_el$");
  ShmCleaned out;
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  std::vector<fs::path> locks;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, segment_lock) || std::regex_match(name, port_lock)) locks.push_back(entry.path());
  }
  for (const fs::path& lock : locks) {
    const auto written = fs::last_write_time(lock, ec);
    if (ec || now - written < min_age || !unlocked(lock)) continue;
    const std::string name = lock.filename().string();
    const std::string segment = name.substr(0, name.size() - 3);
    out.bytes += remove_counted(dir / segment);
    if (segment.rfind("fastrtps_port", 0) == 0) out.bytes += remove_counted(dir / ("sem." + segment + "_mutex"));
    (void)remove_counted(lock);
    ++out.segments;
  }
  return out;
}

}  // namespace comutar::dds
