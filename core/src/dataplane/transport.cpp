// The transports' names on the command line (DataPlaneOptions::Transport).
#include <array>
#include <utility>

#include "dataplane/data_plane.hpp"

namespace comutar {
namespace {

using Transport = DataPlaneOptions::Transport;
constexpr std::array<std::pair<Transport, const char*>, 4> kNames{{{Transport::kDefault, "default"},
                                                                     {Transport::kUdp, "udp"},
                                                                     {Transport::kUdpLoopback, "udp-loopback"},
                                                                     {Transport::kSharedMemory, "shm"}}};

}  // namespace

const char* transport_name(Transport transport) {
  for (const auto& [t, name] : kNames) {
    if (t == transport) return name;
  }
  return "default";
}

Result<Transport> parse_transport(const std::string& name) {
  std::string known;
  for (const auto& [t, n] : kNames) {
    if (name == n) return t;
    known += (known.empty() ? "" : ", ") + std::string(n);
  }
  return Error(ErrorCode::kInvalidArgument, "unknown transport '" + name + "' (known: " + known + ")");
}

}  // namespace comutar
