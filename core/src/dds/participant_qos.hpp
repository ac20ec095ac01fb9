// A participant's QoS from the options: the user's XML profiles, the project's defaults where
// the profiles say nothing, and the transports asked for (--transport).
#pragma once

#include <filesystem>
#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "comutar/result.hpp"
#include "dataplane/data_plane.hpp"

namespace comutar::dds {

// Seconds as a Fast DDS duration.
inline eprosima::fastrtps::Duration_t duration(double seconds) {
  return eprosima::fastrtps::Duration_t(static_cast<long double>(seconds));
}

// The profiles named by the options or by $FASTRTPS_DEFAULT_PROFILES_FILE, loaded; which file,
// empty when none. Fast DDS itself only logs a missing or broken file and goes on without it.
Result<std::string> load_profiles(const DataPlaneOptions& options);
// The participant's name and lease are the project's defaults unless a loaded default profile
// set them: an explicit value in the user's XML wins.
void own_defaults(const DataPlaneOptions& options, eprosima::fastdds::dds::DomainParticipantQos& pqos);
// kUdp / kUdpLoopback / kSharedMemory replace the built-in transports; kDefault keeps them (or
// what a profile set).
void apply_transport(DataPlaneOptions::Transport transport, eprosima::fastdds::dds::DomainParticipantQos& pqos);
// With shared memory and Fast DDS's default ports, the first participant id none of whose two
// unicast port numbers is a file in `shm_dir` (alive, or a dead process's port that peers still
// map: see clean_stale_shm), set in the QoS and returned. Fast DDS 2.9 would otherwise take a
// killed process's number again, reset its port, and peers that still map the old one would
// write into it and never reach the new participant (eProsima/Fast-DDS#5053: a restarted robot
// that never hears the simulator). -1, and the QoS left alone, when the user chose the id or the
// ports, or without shared memory.
int choose_participant_id(int domain, eprosima::fastdds::dds::DomainParticipantQos& pqos,
                          const std::filesystem::path& shm_dir = "/dev/shm");

}  // namespace comutar::dds
