// A participant's QoS from the options: the user's XML profiles, the project's defaults where
// the profiles say nothing, and the transports asked for (--transport).
#pragma once

#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "comutar/result.hpp"
#include "dataplane/data_plane.hpp"

namespace comutar::dds {

// The profiles named by the options or by $FASTRTPS_DEFAULT_PROFILES_FILE, loaded; which file,
// empty when none. Fast DDS itself only logs a missing or broken file and goes on without it.
Result<std::string> load_profiles(const DataPlaneOptions& options);
// The participant's name and lease are the project's defaults unless a loaded default profile
// set them: an explicit value in the user's XML wins.
void own_defaults(const DataPlaneOptions& options, eprosima::fastdds::dds::DomainParticipantQos& pqos);
// kUdp / kUdpLoopback / kSharedMemory replace the built-in transports; kDefault keeps them (or
// what a profile set).
void apply_transport(DataPlaneOptions::Transport transport, eprosima::fastdds::dds::DomainParticipantQos& pqos);

}  // namespace comutar::dds
