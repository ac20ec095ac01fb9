#include "dataplane/provenance.hpp"

#include <algorithm>
#include <type_traits>
#include <variant>

namespace comutar {

namespace {

// Tasks whose supervisors are remembered: the oldest is forgotten past this.
constexpr std::size_t kSupervisedTasks = 20000;

Provenance::Decision drop(std::string why) { return {Provenance::Verdict::kDrop, std::move(why)}; }

bool of_auctioneer(const std::string& auction_id, const std::string& auctioneer) {
  return auction_id.size() > auctioneer.size() + 1 && auction_id.compare(0, auctioneer.size(), auctioneer) == 0 &&
         auction_id[auctioneer.size()] == '/';
}

template <class M>
constexpr bool kFromAuctioneer = std::is_same_v<M, AnnounceMessage> || std::is_same_v<M, AwardMessage> ||
                                 std::is_same_v<M, WithdrawMessage> || std::is_same_v<M, ProgressAckMessage>;

}  // namespace

bool Provenance::claim_robot(const std::string& robot, const PeerId& peer) {
  if (!certified(robot, peer)) return false;  // not a conflict: that peer may never hold the name
  auto it = robots_.find(robot);
  if (it != robots_.end() && it->second != peer) {
    const bool known = std::any_of(conflicts_.begin(), conflicts_.end(),
                                   [&](const Conflict& c) { return c.robot == robot && c.refused == peer; });
    if (!known) conflicts_.push_back({robot, it->second, peer});
    return false;
  }
  robots_[robot] = peer;
  std::erase_if(conflicts_, [&](const Conflict& c) { return c.robot == robot && c.refused == peer; });
  return true;
}

void Provenance::release_robot(const std::string& robot, const PeerId& peer) {
  auto it = robots_.find(robot);
  if (it != robots_.end() && it->second == peer) robots_.erase(it);
  std::erase_if(conflicts_, [&](const Conflict& c) { return c.robot == robot && (c.holder == peer || c.refused == peer); });
}

std::vector<Provenance::Conflict> Provenance::conflicts() const { return conflicts_; }

Provenance::Decision Provenance::robot_speaks(const std::string& name, const PeerId& peer) const {
  if (name.empty()) return drop("it names no robot");
  if (!certified(name, peer)) return drop("it claims to be robot " + name + " without " + name + "'s certificate");
  auto it = robots_.find(name);
  if (it == robots_.end()) return {Verdict::kDefer, "no presence of robot " + name + " heard from its participant"};
  if (it->second != peer) return drop("it claims to be robot " + name + ", whose presence another participant announced");
  return {};
}

// An auctioneer's name is not bound to one participant: a dispatcher restarted on its store
// speaks under its old name from a new participant while the old one's lease still runs (only
// DDS Security tells them apart). It may not be a robot's that another participant announced.
Provenance::Decision Provenance::auctioneer_speaks(const std::string& name, const PeerId& peer) const {
  if (name.empty()) return drop("it names no auctioneer");
  if (!certified(name, peer)) return drop("it claims to be auctioneer " + name + " without " + name + "'s certificate");
  if (auto r = robots_.find(name); r != robots_.end() && r->second != peer) {
    return drop("it claims to be " + name + ", a robot whose presence another participant announced");
  }
  return {};
}

void Provenance::supervised_by(const std::string& task, const std::string& auctioneer) {
  auto [it, fresh] = supervisors_.try_emplace(task);
  if (fresh) {
    supervised_order_.push_back(task);
    if (supervised_order_.size() > kSupervisedTasks) {
      supervisors_.erase(supervised_order_.front());
      supervised_order_.pop_front();
    }
  }
  it->second.insert(auctioneer);
}

bool Provenance::supervises(const std::string& task, const std::string& auctioneer) const {
  auto it = supervisors_.find(task);
  return it != supervisors_.end() && it->second.count(auctioneer) != 0;
}

Provenance::Decision Provenance::check(const AuctionMessage& message, const PeerId& peer) {
  return std::visit(
      [&](const auto& m) -> Decision {
        using M = std::decay_t<decltype(m)>;
        const std::string& name = sender_of(message);
        if constexpr (!kFromAuctioneer<M>) {
          return robot_speaks(name, peer);
        } else {
          Decision d = auctioneer_speaks(name, peer);
          if (d.verdict != Verdict::kAccept) return d;
          if constexpr (std::is_same_v<M, AnnounceMessage>) {
            if (!of_auctioneer(m.auction_id, name)) return drop("auction id '" + m.auction_id + "' is not one of " + name + "'s");
            auctioneers_.insert(name);
            for (const auto& t : m.tasks) supervised_by(t.task_id, name);
          } else if constexpr (std::is_same_v<M, AwardMessage>) {
            if (!of_auctioneer(m.auction_id, name)) return drop("award of auction '" + m.auction_id + "', not one of " + name + "'s");
          } else if constexpr (std::is_same_v<M, ProgressAckMessage>) {
            auctioneers_.insert(name);
            supervised_by(m.task_id, name);
          } else if constexpr (std::is_same_v<M, WithdrawMessage>) {
            // Not only the task's own announcer: a dispatcher that took over (it acknowledges the
            // reports of what it supervises), or re-auctioned the task while this robot was cut
            // off, withdraws it too.
            if (!supervises(m.task_id, name) && auctioneers_.count(name) == 0) {
              return drop("withdraw of task " + m.task_id + " by " + name +
                          ", which has neither announced a round nor acknowledged a report");
            }
          }
          return d;
        }
      },
      message);
}

Provenance::Decision Provenance::check(const DemandMessage& m, const PeerId& peer) {
  Decision d = robot_speaks(m.sender, peer);
  if (d.verdict != Verdict::kAccept) return d;
  switch (m.kind) {
    case DemandKind::kReply:
    case DemandKind::kRevoke:
      if (m.sender != m.owner) return drop(std::string("a ") + to_string(m.kind) + " for owner " + m.owner + " sent by " + m.sender);
      break;
    case DemandKind::kCheck:
    case DemandKind::kReserve:
    case DemandKind::kUpdate:
    case DemandKind::kRelease: {
      const bool others = (!m.holder.empty() && robot_of(m.holder) != m.sender) ||
                          std::any_of(m.demands.begin(), m.demands.end(),
                                      [&](const DemandMessage::Value& v) { return robot_of(v.holder) != m.sender; });
      if (others) return drop(std::string("a ") + to_string(m.kind) + " for holder " + m.holder + " sent by " + m.sender);
      break;
    }
  }
  return d;
}

}  // namespace comutar
