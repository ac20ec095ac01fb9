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

// A participant's discovery lease, in liveliness leases (2 s: 20 s). Presence (a robot on the
// market or not) is the announcement writer's liveliness, so this lease only decides when a
// silent participant's endpoints are dropped. Short (it was 3, 6 s), a process paused past it
// came back to peers that had dropped it while it had not dropped them, and with shared memory
// it then stopped hearing the simulator within seconds (a robot that exits on resume).
constexpr double kParticipantLeases = 10.0;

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
    discovery.leaseDuration = duration(std::max(1.0, kParticipantLeases * options.liveliness_lease));
    discovery.leaseDuration_announcementperiod = duration(std::max(0.3, options.liveliness_lease));
  }
}

namespace {

// A shared-memory port whose listener has not woken for this long is "not healthy": Fast DDS
// 2.9's peers then remove it and create it again, while the listener, if it was only paused
// (SIGSTOP, a starved machine), goes on reading the removed one and never hears them again. Fast
// DDS's 1 s default turned every pause past 1 s into a robot deaf to the simulator; this lets a
// process paused up to a minute resume.
constexpr std::uint32_t kShmHealthyCheckMs = 60'000;

std::shared_ptr<eprosima::fastdds::rtps::SharedMemTransportDescriptor> shared_memory() {
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->healthy_check_timeout_ms(kShmHealthyCheckMs);
  return shm;
}

}  // namespace

void apply_transport(DataPlaneOptions::Transport transport, fdds::DomainParticipantQos& pqos) {
  using Transport = DataPlaneOptions::Transport;
  auto& t = pqos.transport();
  if (transport == Transport::kUdp || transport == Transport::kUdpLoopback) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    if (transport == Transport::kUdpLoopback) udp->interfaceWhiteList.emplace_back("127.0.0.1");
    t.use_builtin_transports = false;
    t.user_transports.push_back(udp);
  } else if (transport == Transport::kSharedMemory) {
    t.use_builtin_transports = false;
    t.user_transports.push_back(shared_memory());
  } else if (t.use_builtin_transports && t.user_transports.empty()) {
    // Fast DDS's built-in pair, as it builds them, but with the longer shared-memory health check.
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->sendBufferSize = t.send_socket_buffer_size;
    udp->receiveBufferSize = t.listen_socket_buffer_size;
    auto shm = shared_memory();
    if (const std::uint32_t bytes = std::max(t.send_socket_buffer_size, t.listen_socket_buffer_size); bytes > 0) {
      shm->segment_size(2 * bytes);  // as Fast DDS: Linux doubles a socket's buffer in the kernel
    }
    shm->max_message_size(udp->max_message_size());
    t.use_builtin_transports = false;
    t.user_transports = {udp, shm};
  }
}

namespace {

bool uses_shared_memory(const fdds::DomainParticipantQos& pqos) {
  if (pqos.transport().use_builtin_transports) return true;  // UDPv4 and shared memory
  const auto& user = pqos.transport().user_transports;
  return std::any_of(user.begin(), user.end(), [](const auto& t) {
    return std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t) != nullptr;
  });
}

}  // namespace

int choose_participant_id(int domain, fdds::DomainParticipantQos& pqos, const std::filesystem::path& shm_dir) {
  auto& wire = pqos.wire_protocol();
  const eprosima::fastrtps::rtps::PortParameters defaults;
  const auto& port = wire.port;
  if (wire.participant_id >= 0 || !uses_shared_memory(pqos) || !(port == defaults)) {
    return -1;  // the user's choice, or nothing to avoid
  }
  std::error_code ec;
  const auto exists = [&](std::uint32_t p) { return std::filesystem::exists(shm_dir / ("fastrtps_port" + std::to_string(p)), ec); };
  const std::uint32_t base = port.portBase + port.domainIDGain * static_cast<std::uint32_t>(domain);
  for (std::uint32_t id = 0; port.offsetd3 + port.participantIDGain * id < port.domainIDGain; ++id) {
    const std::uint32_t metatraffic = base + port.offsetd1 + port.participantIDGain * id;
    const std::uint32_t user = base + port.offsetd3 + port.participantIDGain * id;
    if (!exists(metatraffic) && !exists(user)) {
      wire.participant_id = static_cast<std::int32_t>(id);
      return wire.participant_id;
    }
  }
  return -1;  // every number taken: Fast DDS's own choice
}

}  // namespace comutar::dds
