// Which robots are present, from the presence writers the participant has heard
// (rt/comutar/robots): present, lapsed (silent past the lease, still matched) or refused (a second
// live participant announcing an id another holds: dataplane/provenance.hpp). A refused
// presence takes the name once its holder is gone. Each change returns what the data plane
// reports (joined, left) and the messages the guard held for a robot now present.
#pragma once

#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/rtps/common/InstanceHandle.h>

#include "dataplane/data_plane.hpp"
#include "dds/channel.hpp"
#include "dds/message_guard.hpp"

namespace comutar::dds {

inline PeerId peer_of(const fdds::InstanceHandle_t& endpoint) { return peer_id(participant_of(endpoint)); }

class PresenceBook {
 public:
  using Handle = fdds::InstanceHandle_t;
  struct Changes {
    std::vector<std::pair<PresenceChange, RobotPresence>> events;
    std::vector<std::pair<MessageGuard::Message, PeerId>> ready;  // for MessageGuard::admit
  };

  explicit PresenceBook(MessageGuard& guard) : guard_(guard) {}

  Changes heard(const Handle& writer, const RobotPresence& p);
  Changes lapsed(const Handle& writer);   // silent past its lease
  Changes revived(const Handle& writer);  // alive again
  Changes left(const Handle& writer);     // unmatched: gone for good

  std::vector<RobotPresence> robots() const;
  std::vector<ParticipantKey> participants_of(const std::string& robot_id) const;
  std::vector<PresenceConflict> conflicts() const;

 private:
  // `writer`'s presence given up (lapsed or left): the refused one of that name, if any, takes it.
  void free_name(const Handle& writer, const RobotPresence& gone, Changes& out);
  bool take(const Handle& writer, const RobotPresence& p, Changes& out);

  MessageGuard& guard_;
  mutable std::mutex mutex_;
  std::map<Handle, RobotPresence> present_, lapsed_, refused_;
};

}  // namespace comutar::dds
