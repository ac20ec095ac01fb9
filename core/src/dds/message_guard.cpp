#include "dds/message_guard.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "model/format.hpp"

namespace comutar::dds {

namespace {

using SteadyClock = std::chrono::steady_clock;

// Names in the log come from the wire: clipped.
constexpr std::size_t kLoggedNames = 4096;

}  // namespace

void MessageGuard::refuse(const PeerId& peer, const std::string& name, const std::string& why) {
  if (logged_.size() >= kLoggedNames || !logged_.emplace(peer, name).second) return;
  spdlog::warn("[{}] dropping messages from participant {} as '{}': {} (logged once)", me_, peer, clipped(name, 80),
               clipped(why, 200));
}

// (A loop, not erase_if: clang's lock analysis does not see mutex_ held inside a lambda.)
void MessageGuard::expire(SteadyClock::time_point now) {
  for (auto it = held_.begin(); it != held_.end();) {
    if (it->until > now) {
      ++it;
      continue;
    }
    refuse(it->peer, it->name, "no presence of robot " + it->name + " came from its participant within " +
                                   format_number(kHoldSeconds) + " s");
    it = held_.erase(it);
  }
}

namespace {

// The visitor of check(): a lambda there would touch provenance_ where clang's lock analysis
// cannot see that mutex_ is held (it does not follow locks into lambdas).
struct ProvenanceCheck {
  Provenance& provenance;
  const PeerId& peer;
  std::string& name;
  template <class M>
  Provenance::Decision operator()(const M& x) const {
    if constexpr (std::is_same_v<M, AuctionMessage>) {
      name = sender_of(x);
    } else {
      name = x.sender;
    }
    return provenance.check(x, peer);
  }
};

}  // namespace

Provenance::Decision MessageGuard::check(const Message& m, const PeerId& peer, std::string& name) {
  return std::visit(ProvenanceCheck{provenance_, peer, name}, m);
}

void MessageGuard::admit(Message m, const PeerId& peer, const Deliver& deliver) {
  std::string name;
  {
    MutexLock lock(mutex_);
    const auto now = SteadyClock::now();
    expire(now);
    const Provenance::Decision d = check(m, peer, name);
    if (d.verdict == Provenance::Verdict::kDrop) return refuse(peer, name, d.why);
    if (d.verdict == Provenance::Verdict::kDefer) {
      if (held_.size() >= kHeld) return refuse(peer, name, d.why + ", and too many messages wait already");
      held_.push_back({std::move(m), peer, name, now + std::chrono::milliseconds(static_cast<int>(kHoldSeconds * 1000))});
      return;
    }
  }
  if (deliver) deliver(m, peer);
}

std::optional<std::vector<MessageGuard::Message>> MessageGuard::claim_robot(const std::string& robot, const PeerId& peer) {
  MutexLock lock(mutex_);
  if (!provenance_.claim_robot(robot, peer)) {
    refuse(peer, robot,
           provenance_.certified(robot, peer)
               ? "a second presence of robot " + robot + ", which another participant announced"
               : "a presence of robot " + robot + " from a participant without " + robot + "'s certificate");
    return std::nullopt;
  }
  std::vector<Message> ready;
  std::erase_if(held_, [&](Held& h) {
    if (h.peer != peer || h.name != robot) return false;
    ready.push_back(std::move(h.message));
    return true;
  });
  return ready;
}

void MessageGuard::release_robot(const std::string& robot, const PeerId& peer) {
  MutexLock lock(mutex_);
  provenance_.release_robot(robot, peer);
}

std::vector<Provenance::Conflict> MessageGuard::conflicts() const {
  MutexLock lock(mutex_);
  return provenance_.conflicts();
}

}  // namespace comutar::dds
