// The data plane's checks of who sent what (dataplane/provenance.hpp says which), applied to
// every auction and demand message as it arrives, before anything of the framework sees it. A
// message dropped is logged once per participant and name; a robot's message that came before
// its presence is held (at most kHeld, for kHoldSeconds) and delivered once the presence is heard.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "dataplane/provenance.hpp"
#include "model/sync.hpp"

namespace comutar::dds {

class MessageGuard {
 public:
  static constexpr std::size_t kHeld = 1000;
  static constexpr double kHoldSeconds = 5.0;
  using Message = std::variant<AuctionMessage, DemandMessage>;
  using Deliver = std::function<void(const Message&, const PeerId& from)>;

  // `me` names this participant in the log.
  explicit MessageGuard(std::string me) : me_(std::move(me)) {}
  // DDS Security on: names bound to certificates too (Provenance::bind_names). Before any message.
  void bind_names(Provenance::Certifier certifier) {
    MutexLock lock(mutex_);
    provenance_.bind_names(std::move(certifier));
  }

  // Delivers `m` from `peer` now, once its sender's presence is heard, or never.
  void admit(Message m, const PeerId& peer, const Deliver& deliver);
  // A presence of `robot` from `peer`: nullopt while another participant holds the name, else
  // what was held for it (for admit() again, once the robot is among those present).
  std::optional<std::vector<Message>> claim_robot(const std::string& robot, const PeerId& peer);
  void release_robot(const std::string& robot, const PeerId& peer);
  std::vector<Provenance::Conflict> conflicts() const;

 private:
  struct Held {
    Message message;
    PeerId peer;
    std::string name;
    std::chrono::steady_clock::time_point until;
  };
  void refuse(const PeerId& peer, const std::string& name, const std::string& why) COMUTAR_REQUIRES(mutex_);
  void expire(std::chrono::steady_clock::time_point now) COMUTAR_REQUIRES(mutex_);
  // Provenance's verdict on `m`, and the name it claims (under mutex_).
  Provenance::Decision check(const Message& m, const PeerId& peer, std::string& name) COMUTAR_REQUIRES(mutex_);

  const std::string me_;
  mutable Mutex mutex_;
  Provenance provenance_ COMUTAR_GUARDED_BY(mutex_);
  std::vector<Held> held_ COMUTAR_GUARDED_BY(mutex_);
  std::set<std::pair<PeerId, std::string>> logged_ COMUTAR_GUARDED_BY(mutex_);
};

}  // namespace comutar::dds
