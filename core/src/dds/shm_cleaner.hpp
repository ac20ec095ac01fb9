// Shared-memory files that Fast DDS processes leave in /dev/shm when they are killed: each
// segment and port has an "_el" lock file its owner holds (flock) while it runs, so an unlocked
// one belongs to a process that is gone. Fast DDS's own cleaner (`fastdds shm clean`) works the
// same way; this one runs once per process at start, and spares files younger than `min_age`
// (a process may be between creating a lock file and taking it). A dead process's port that a
// live process still maps is kept (a tombstone; see choose_participant_id). Files Fast DDS keeps
// no lock for (data-sharing pools, ports left behind) go once no running process maps them.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>

namespace comutar::dds {

struct ShmCleaned {
  std::size_t segments = 0;  // segments and ports removed
  std::uintmax_t bytes = 0;
  std::size_t ports_kept = 0;  // dead processes' ports kept because live peers map them
};

ShmCleaned clean_stale_shm(const std::filesystem::path& dir = "/dev/shm",
                           std::chrono::seconds min_age = std::chrono::seconds(5));

}  // namespace comutar::dds
