// A workaround for a data race in Fast DDS 2.9.1 (Debian 12's), fixed upstream in 2.9.2 and
// 2.10.0 (eProsima/Fast-DDS#3362, "Replaced SecurityManager temporary ProxyDatas with ProxyPools").
//
// Under DDS Security, a participant that discovers another calls
// SecurityManager::discovered_participant() from the thread of the socket the announcement came
// in on: UDP multicast, UDP unicast and shared memory each have one. That function matches the
// peer's handshake endpoints through one proxy object per SecurityManager (match_builtin_endpoints
// fills `temp_stateless_writer_proxy_data_` and hands it to the stateless reader), with no lock.
// Two peers discovered at the same instant on two threads overwrite each other's proxy: one of
// them is matched twice and the other never. The stateless reader then drops every handshake
// message that peer sends, both sides wait for ever, and the pair never authenticates: no error,
// no warning, the peers simply never see each other. With 11 secured participants started
// together, 1 to 7 of the 55 pairs were lost in about a third of the starts (docs/security.md).
//
// libfastrtps calls discovered_participant() through its PLT, so this library, which comes before
// libfastrtps in every comutar process's symbol search order, defines the same symbol and calls
// Fast DDS's own under one lock per process: discoveries are handled one at a time, which is what
// the proxy needs. The lock is taken by that function alone; the threads that call it hold no
// Fast DDS lock when they do (PDPListener releases its own before), so it cannot deadlock. A
// time limit is kept anyway: a wait past it is logged and the call goes ahead unserialized.
#include <dlfcn.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include <spdlog/spdlog.h>

#include "dds/discovery_serializer.hpp"

#define COMUTAR_DISCOVERED_PARTICIPANT \
  "_ZN8eprosima8fastrtps4rtps8security15SecurityManager22discovered_participantERKNS1_20ParticipantProxyDataE"

namespace comutar::dds {
namespace {

// bool SecurityManager::discovered_participant(const ParticipantProxyData&), as Fast DDS 2.9
// exports it: the object, then the reference, in the registers a free function uses.
using DiscoveredParticipant = bool (*)(void* security_manager, const void* participant_data);
constexpr std::chrono::seconds kMostWait{5};

std::timed_mutex& discovery_lock() {
  static std::timed_mutex m;
  return m;
}

std::atomic<unsigned long> g_serialized{0};

DiscoveredParticipant fast_dds_own() {
  static const auto real = [] {
    void* f = ::dlvsym(RTLD_NEXT, COMUTAR_DISCOVERED_PARTICIPANT, "CODEABI_1.0");
    if (f == nullptr) f = ::dlsym(RTLD_NEXT, COMUTAR_DISCOVERED_PARTICIPANT);
    return reinterpret_cast<DiscoveredParticipant>(f);
  }();
  return real;
}

// False when COMUTAR_FASTDDS_UNSERIALIZED_DISCOVERY is set: the race back, for an A/B run.
bool discovery_serialized() {
  static const bool off = std::getenv("COMUTAR_FASTDDS_UNSERIALIZED_DISCOVERY") != nullptr;
  return !off;
}

}  // namespace

unsigned long serialized_discoveries() { return g_serialized.load(std::memory_order_relaxed); }

}  // namespace comutar::dds

extern "C" __attribute__((visibility("default"))) bool comutar_serialized_discovered_participant(
    void* security_manager, const void* participant_data) __asm__(COMUTAR_DISCOVERED_PARTICIPANT);

extern "C" bool comutar_serialized_discovered_participant(void* security_manager, const void* participant_data) {
  using namespace comutar::dds;
  const DiscoveredParticipant real = fast_dds_own();
  if (real == nullptr) {  // only libfastrtps calls this, and it defines the function
    std::fputs("fatal: Fast DDS's SecurityManager::discovered_participant() was not found\n", stderr);
    std::abort();
  }
  g_serialized.fetch_add(1, std::memory_order_relaxed);
  if (!discovery_serialized()) return real(security_manager, participant_data);
  std::unique_lock<std::timed_mutex> lock(discovery_lock(), std::defer_lock);
  if (!lock.try_lock_for(kMostWait)) {
    spdlog::warn("DDS Security: a participant's discovery waited {} s for another's; it goes ahead at once",
                 kMostWait.count());
  }
  return real(security_manager, participant_data);
}
