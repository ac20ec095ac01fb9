#include "dds/participant_qos.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

namespace comutar::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

eprosima::fastrtps::Duration_t duration(double seconds) {
  return eprosima::fastrtps::Duration_t(static_cast<long double>(seconds));
}

}  // namespace

Result<std::string> load_profiles(const DataPlaneOptions& options) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  std::string file;
  std::string source;
  if (options.profiles_file) {
    file = *options.profiles_file;
  } else if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env != nullptr && *env != '\0') {
    file = env;
    source = "FASTRTPS_DEFAULT_PROFILES_FILE=";
  }
  std::error_code ec;
  if (!file.empty() && !std::filesystem::is_regular_file(file, ec)) {
    return Error(ErrorCode::kNotFound, source + file + ": no such Fast DDS XML profiles file");
  }
  factory->load_profiles();  // the environment's file, or DEFAULT_FASTRTPS_PROFILES.xml here, if any
  if (file.empty()) return std::string();
  if (factory->load_XML_profiles_file(file) != ReturnCode::RETCODE_OK) {
    fdds::Log::Flush();  // Fast DDS's own lines first, so that ours is not written across them
    return Error(ErrorCode::kInvalidArgument, source + file + ": not a valid Fast DDS XML profiles file (Fast DDS "
                                                              "logged why above)");
  }
  // The default participant QoS again, now from the file's default profile if it has one.
  (void)factory->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT);
  return file;
}

void own_defaults(const DataPlaneOptions& options, fdds::DomainParticipantQos& pqos) {
  const fdds::DomainParticipantQos library;  // Fast DDS' own defaults
  if (pqos.name() == library.name()) pqos.name(options.participant_name);
  auto& discovery = pqos.wire_protocol().builtin.discovery_config;
  const auto& library_discovery = library.wire_protocol().builtin.discovery_config;
  if (discovery.leaseDuration == library_discovery.leaseDuration &&
      discovery.leaseDuration_announcementperiod == library_discovery.leaseDuration_announcementperiod) {
    discovery.leaseDuration = duration(std::max(1.0, 3 * options.liveliness_lease));
    discovery.leaseDuration_announcementperiod = duration(std::max(0.3, options.liveliness_lease));
  }
}

void apply_transport(DataPlaneOptions::Transport transport, fdds::DomainParticipantQos& pqos) {
  using Transport = DataPlaneOptions::Transport;
  if (transport == Transport::kUdp || transport == Transport::kUdpLoopback) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    if (transport == Transport::kUdpLoopback) udp->interfaceWhiteList.emplace_back("127.0.0.1");
    pqos.transport().use_builtin_transports = false;
    pqos.transport().user_transports.push_back(udp);
  } else if (transport == Transport::kSharedMemory) {
    pqos.transport().use_builtin_transports = false;
    pqos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  }
}

}  // namespace comutar::dds
