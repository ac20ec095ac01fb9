#include "dds/presence_book.hpp"

namespace comutar::dds {

bool PresenceBook::take(const Handle& writer, const RobotPresence& p, Changes& out) {
  auto ready = guard_.claim_robot(p.robot_id, peer_of(writer));
  if (!ready) return false;
  present_[writer] = p;
  out.events.emplace_back(PresenceChange::kJoined, p);
  for (auto& m : *ready) out.ready.emplace_back(std::move(m), peer_of(writer));
  return true;
}

PresenceBook::Changes PresenceBook::heard(const Handle& writer, const RobotPresence& p) {
  Changes out;
  std::lock_guard<std::mutex> lock(mutex_);
  lapsed_.erase(writer);
  if (auto it = present_.find(writer); it != present_.end()) {
    if (it->second.robot_id == p.robot_id) {
      it->second = p;  // an update of the same presence
      return out;
    }
    // The writer now names another robot: the old one leaves, and the new name is claimed as
    // any other (an update must not take a name past the checks).
    const RobotPresence old = it->second;
    present_.erase(it);
    free_name(writer, old, out);
  }
  refused_.erase(writer);
  if (!take(writer, p, out)) refused_[writer] = p;
  return out;
}

void PresenceBook::free_name(const Handle& writer, const RobotPresence& gone, Changes& out) {
  guard_.release_robot(gone.robot_id, peer_of(writer));
  out.events.emplace_back(PresenceChange::kLeft, gone);
  for (auto it = refused_.begin(); it != refused_.end(); ++it) {
    if (it->second.robot_id != gone.robot_id) continue;
    const Handle next = it->first;
    const RobotPresence p = it->second;
    refused_.erase(it);
    if (!take(next, p, out)) refused_[next] = p;
    return;
  }
}

PresenceBook::Changes PresenceBook::lapsed(const Handle& writer) {
  Changes out;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = present_.find(writer);
  if (it == present_.end()) return out;
  const RobotPresence gone = it->second;
  lapsed_[writer] = gone;
  present_.erase(it);
  free_name(writer, gone, out);
  return out;
}

PresenceBook::Changes PresenceBook::revived(const Handle& writer) {
  Changes out;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = lapsed_.find(writer);
  if (it == lapsed_.end() || present_.count(writer) != 0) return out;
  const RobotPresence back = it->second;
  lapsed_.erase(it);
  if (!take(writer, back, out)) refused_[writer] = back;  // another took the name meanwhile
  return out;
}

PresenceBook::Changes PresenceBook::left(const Handle& writer) {
  Changes out = lapsed(writer);
  std::lock_guard<std::mutex> lock(mutex_);
  lapsed_.erase(writer);
  if (auto it = refused_.find(writer); it != refused_.end()) {
    guard_.release_robot(it->second.robot_id, peer_of(writer));
    refused_.erase(it);
  }
  return out;
}

std::vector<RobotPresence> PresenceBook::robots() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<RobotPresence> out;
  for (const auto& [handle, r] : present_) out.push_back(r);
  return out;
}

std::vector<ParticipantKey> PresenceBook::participants_of(const std::string& robot_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ParticipantKey> out;
  for (const auto& [handle, r] : present_) {
    if (r.robot_id == robot_id) out.push_back(participant_of(handle));
  }
  return out;
}

std::vector<PresenceConflict> PresenceBook::conflicts() const {
  std::vector<PresenceConflict> out;
  for (const Provenance::Conflict& c : guard_.conflicts()) out.push_back({c.robot, c.holder, c.refused});
  return out;
}

}  // namespace comutar::dds
