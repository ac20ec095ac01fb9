// Shared-memory files that Fast DDS processes leave in /dev/shm when they are killed: each
// segment and port has an "_el" lock file its owner holds (flock) while it runs, so an unlocked
// one belongs to a process that is gone. Fast DDS's own cleaner (`fastdds shm clean`) works the
// same way; this one runs once per process at start, and spares files younger than `min_age`
// (a process may be between creating a lock file and taking it).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>

namespace comutar::dds {

struct ShmCleaned {
  std::size_t segments = 0;  // segments and ports removed
  std::uintmax_t bytes = 0;
};

ShmCleaned clean_stale_shm(const std::filesystem::path& dir = "/dev/shm",
                           std::chrono::seconds min_age = std::chrono::seconds(5));

}  // namespace comutar::dds
