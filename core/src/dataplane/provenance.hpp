// Who may say what on the market when DDS Security is off (docs/security.md, "Security off").
// Every auction and demand message claims a name (a robot's, an auctioneer's); the data plane
// knows which participant wrote it, and drops a message whose name another participant speaks
// for:
//   - a robot's name belongs to the participant whose presence announced it; a second live
//     participant announcing the same id is refused (a conflict, `comutar robots` lists it)
//     until the first is gone;
//   - a robot's messages (bids, start reports, requests, offers, releases, progress, demands)
//     count only from that participant; one whose presence was not heard yet waits for it;
//   - an auctioneer's name is not a robot's that another participant announced; announcements
//     and awards name an auction of their auctioneer's ("<auctioneer>/<n>"); a withdraw comes
//     from an auctioneer that announced rounds or acknowledged reports (a dispatcher that took
//     over supervises what another announced);
//   - a demand is sent by its holder's robot, a reply or revoke by the owner.
// With DDS Security (bind_names), each name must also be its sender's certificate's.
// What this cannot stop without DDS Security: a participant that plays every part itself under
// names nobody else holds (a made-up robot with its own presence, an auctioneer of its own), or
// one that speaks in an auctioneer's name (auctioneers have no presence to bind a name to).
#pragma once

#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dataplane/auction_messages.hpp"
#include "dataplane/data_plane.hpp"
#include "model/names.hpp"

namespace comutar {

// A participant as the data plane names it (its GUID prefix, in hex).
using PeerId = std::string;

class Provenance {
 public:
  enum class Verdict { kAccept, kDefer, kDrop };  // kDefer: until the sender's presence is heard
  struct Decision {
    Verdict verdict = Verdict::kAccept;
    std::string why;  // for kDefer and kDrop
  };
  struct Conflict {
    std::string robot;
    PeerId holder, refused;
  };

  // With DDS Security: whether `peer` authenticated with `name`'s certificate. Once set, every
  // name a message or a presence claims (a robot's, an auctioneer's) must be its sender's
  // certificate's, on top of the rules above.
  using Certifier = std::function<bool(const std::string& name, const PeerId& peer)>;

  Provenance() = default;
  void bind_names(Certifier certifier) { certifier_ = std::move(certifier); }
  // True without a certifier.
  bool certified(const std::string& name, const PeerId& peer) const { return !certifier_ || certifier_(name, peer); }

  // A presence of `robot` from `peer`: false, and a conflict kept, while another participant's
  // presence holds the name.
  bool claim_robot(const std::string& robot, const PeerId& peer);
  // `peer`'s presence of `robot` is gone (lapsed or left): the name is free.
  void release_robot(const std::string& robot, const PeerId& peer);
  Decision check(const AuctionMessage& m, const PeerId& peer);
  Decision check(const DemandMessage& m, const PeerId& peer);
  std::vector<Conflict> conflicts() const;

 private:
  Decision robot_speaks(const std::string& name, const PeerId& peer) const;
  Decision auctioneer_speaks(const std::string& name, const PeerId& peer) const;
  void supervised_by(const std::string& task, const std::string& auctioneer);
  bool supervises(const std::string& task, const std::string& auctioneer) const;

  Certifier certifier_;
  std::map<std::string, PeerId> robots_;  // by presence
  std::vector<Conflict> conflicts_;
  std::map<std::string, std::set<std::string>> supervisors_;  // task -> auctioneers that announced or acknowledged it
  std::deque<std::string> supervised_order_;                  // oldest first, to bound supervisors_
  std::set<std::string> auctioneers_;  // names that announced a round or acknowledged a report
};

}  // namespace comutar
