// The auction's messages as plain structs, one per role, each on its own topic
// (idl/comutar/msg/Auction.idl has their wire form; docs/auction.md the table of topics and who writes each).
// The auctioneer writes announcements, awards and withdrawals; robots write bids, start reports,
// the coalition requests, offers and releases among themselves, and progress.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace comutar {

// A round announces one task, or several together (a joint round: one answer per robot with an
// entry per task, one award for all).
enum class RoundKind { kSingleTask, kJoint };

struct AnnounceMessage {
  struct Task {
    std::string task_id, task_kind, params_json;
  };
  std::string auction_id;  // "<auctioneer>/<n>"
  std::string auctioneer;
  RoundKind round = RoundKind::kSingleTask;
  double deadline = 0.0;  // s after sending
  std::vector<std::string> excluded;  // robots not asked
  std::vector<Task> tasks;            // one for a single-task round
};

struct BidsMessage {
  enum class Answer { kBid, kRefusal };
  struct Entry {
    std::string task_id;
    Answer answer = Answer::kRefusal;
    std::string instance;  // a bid's lead action
    double cost = 0.0;
    std::vector<std::string> members;  // a bid's coalition, "<robot>/<instance>"
    bool held = true;                  // false: an alternative quoted in a joint round
    std::string reason;                // a refusal's
  };
  std::string recipient;  // the auctioneer
  std::string bidder;
  std::string auction_id;
  RoundKind round = RoundKind::kSingleTask;
  std::vector<Entry> answers;  // one per task of the round
};

struct AwardMessage {
  struct Entry {
    std::string task_id;
    std::string bidder;  // empty: nobody won it
    std::string instance;
    double cost = 0.0;
    std::vector<std::string> members;
    bool held = true;
  };
  std::string auction_id, auctioneer;
  RoundKind round = RoundKind::kSingleTask;
  std::vector<Entry> awards;  // one per task of the round
  // s (wall clock): the auctioneer's holder lease (fencing). A robot that runs members leases
  // each holding from when it answered the round; 0: none.
  double holder_lease = 0.0;
};

struct StartedMessage {
  struct Task {
    std::string task_id;
    std::vector<std::string> failed;  // members that could not start, with why
  };
  std::string recipient;  // the auctioneer
  std::string robot;
  std::string auction_id;
  RoundKind round = RoundKind::kSingleTask;
  std::vector<Task> tasks;
};

struct WithdrawMessage {
  std::string task_id, auctioneer;
  std::string auction_id;  // the round withdrawn: what is held for another round stays; empty: any
};

struct RequestMessage {
  std::string request_id;  // "<requester>/q<n>"
  std::string requester, auction_id, task_id;
  int depth = 0;
  double deadline = 0.0;  // s after sending
  std::string type_name, from_action;
};

struct OfferMessage {
  std::string recipient;  // the requester
  std::string producer, request_id, auction_id, task_id;
  bool offered = false;  // false: declined, with `reason`
  std::string instance, port, type_name, topic;
  double cost = 0.0;
  std::vector<std::string> members;
  std::string reason;
};

struct ReleaseMessage {
  std::string recipient;  // the producer
  std::string requester, task_id, instance;
};

// The last dynamic window of a robot (Fig. 8).
struct WindowCounts {
  std::uint32_t sampled = 0, outside = 0, blocked = 0, refused = 0, admissible = 0;
};

struct MotionState {
  std::uint32_t stalls = 0;
  std::string stopped;
  double still_for = 0.0;
  std::string still_because;
};

struct ProgressMessage {
  std::string robot;
  std::uint32_t seq = 0;  // the robot's count of its reports
  std::string task_id, auction_id;
  std::string lead;        // empty on a helper
  double progress = -1.0;  // of the lead; -1 on a helper
  std::string remaining_json;
  std::vector<std::string> failed, active;
  WindowCounts window;
  MotionState motion;
};

// The supervising auctioneer's answer to a report: the holding of (task_id, auction_id) is good
// for `lease` seconds of the robot's wall clock from when it sent report `seq`.
struct ProgressAckMessage {
  std::string recipient, auctioneer, task_id, auction_id;
  std::uint32_t seq = 0;
  double lease = 0.0;
};
// s: a dispatcher's holder lease unless told otherwise, as long as the liveliness lease (a
// robot held still that long is taken as gone by the others as long).
inline constexpr double kDefaultHolderLease = 2.0;

// Any message of the auction. The alternatives' order is AuctionTopic's.
using AuctionMessage = std::variant<AnnounceMessage, BidsMessage, AwardMessage, StartedMessage, WithdrawMessage,
                                    RequestMessage, OfferMessage, ReleaseMessage, ProgressMessage, ProgressAckMessage>;

enum class AuctionTopic : std::size_t {
  kAnnounce, kBids, kAward, kStarted, kWithdraw, kRequest, kOffer, kRelease, kProgress, kProgressAck
};
inline constexpr std::size_t kAuctionTopicCount = std::variant_size_v<AuctionMessage>;

// "rt/comutar/auction/announce", ...: ROS 2 naming (the "rt/" prefix of a ROS 2 topic on DDS).
inline constexpr std::array<const char*, kAuctionTopicCount> kAuctionTopicNames{
    "rt/comutar/auction/announce",   "rt/comutar/auction/bids",      "rt/comutar/auction/award",
    "rt/comutar/auction/started",    "rt/comutar/auction/withdraw",  "rt/comutar/coalition/request",
    "rt/comutar/coalition/offer",    "rt/comutar/coalition/release", "rt/comutar/progress",
    "rt/comutar/progress/ack"};

inline AuctionTopic topic_of(const AuctionMessage& m) { return static_cast<AuctionTopic>(m.index()); }
inline const char* topic_name(AuctionTopic t) { return kAuctionTopicNames[static_cast<std::size_t>(t)]; }
// Whether a role's messages are for one participant (they lead with a `recipient`).
template <class Message>
inline constexpr bool kAddressed = requires(const Message& m) { m.recipient; };
// The participant that wrote it (the role's own field: auctioneer, bidder, robot, ...).
const std::string& sender_of(const AuctionMessage& m);
// Sets the role's sender field.
void set_sender(AuctionMessage& m, const std::string& sender);
// The participant it is for; empty: everyone.
const std::string& recipient_of(const AuctionMessage& m);

}  // namespace comutar
