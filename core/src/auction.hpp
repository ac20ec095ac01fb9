// Task allocation (paper §III-C, Alg. 1): a single-round Contract-Net auction that forms
// coalitions of actions across robots. The auctioneer announces a task; every robot's
// participant offers, for each idle action able to accomplish it, the chain that action needs:
// its local producers, and for inputs no local producer can serve, producers on other robots
// found by asking them in turn (each deeper request with a shorter deadline). A bid holds a
// tentative reservation of everything in its coalition, so concurrent auctions cannot double-book
// a resource; the auctioneer awards the cheapest bid, the winners activate and connect their
// data, and every other bid's reservations are released.
//
// This file is the protocol's logic; `InProcessMarket` delivers its messages by direct calls for
// the embedded runtime (deterministic, and the baseline of the benchmarks).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "robot.hpp"

namespace comutar {

struct Bid {
  std::string task_id;
  std::string bidder;                  // robot id
  std::string instance;                // the action that accomplishes the task
  std::vector<std::string> coalition;  // "<robot>/<instance>", every member holding a reservation
  double cost = 0.0;                   // total cost of the members (Alg. 1)
};

// A producer on another robot, offered for one input of a bidder's chain.
struct ProducerOffer {
  std::string robot, instance, port, type;
  std::vector<std::string> coalition;  // the producer's own chain (and beyond)
  double cost = 0.0;
};

class Market;

// One robot's side of the auction.
class AuctionParticipant {
 public:
  explicit AuctionParticipant(Robot& robot) : robot_(robot) {}
  Robot& robot() { return robot_; }
  const std::string& id() const { return robot_.id(); }

  // Alg. 1 on this robot: the cheapest complete coalition one of its idle actions can form for
  // `task`, with every member's resources reserved until settle(); nullopt when none can.
  std::optional<Bid> bid(const TaskSpec& task, Market& market, Time t, int depth, std::string* why = nullptr);
  // Can this robot produce `type` for `task` (its producer's chain admitted, tentatively)?
  // `from_action`, when not empty, restricts the producer to instances of that action.
  std::optional<ProducerOffer> offer(const std::string& type, const std::string& from_action, const std::string& task_id,
                                     Market& market, Time t, int depth);
  // The auction's outcome for this robot: the winner's members activate; everything else this
  // robot holds for the task is released.
  void settle(const std::string& task_id, const std::optional<Bid>& winner, Time t);
  // Releases what a task holds here (a task given up, a robot stopping).
  void release_task(const std::string& task_id, Time t);
 private:
  Robot& robot_;
  // task id -> instances on this robot reserved for it (tentatively or, once won, running).
  std::map<std::string, std::vector<std::string>> held_;
  // task id -> inputs fed from other robots: (instance, port).
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> fed_;
};

// The robots an auction reaches.
class Market {
 public:
  virtual ~Market() = default;
  virtual std::vector<AuctionParticipant*> participants() = 0;
  AuctionParticipant* find(const std::string& robot);
  // Feeds `consumer`'s input from `producer`'s output (in process, or a data-plane connection).
  virtual std::shared_ptr<InputFeed> feed(const ProducerOffer& producer) = 0;
  // How deep coalition requests may go (each level gets a shorter deadline in the DDS market).
  int max_depth = 3;
  std::size_t messages = 0;  // coalition requests and answers in the auction under way
};

// Every robot of an embedded runtime, reached by direct calls.
class InProcessMarket final : public Market {
 public:
  void add(AuctionParticipant* p) { participants_.push_back(p); }
  void remove(const std::string& robot);
  std::vector<AuctionParticipant*> participants() override { return participants_; }
  std::shared_ptr<InputFeed> feed(const ProducerOffer& producer) override;

 private:
  std::vector<AuctionParticipant*> participants_;
};

struct AuctionOutcome {
  std::string task_id;
  std::optional<Bid> winner;
  std::vector<Bid> bids;                 // valid bids received
  std::vector<std::string> refusals;     // robots that did not bid, and why
  std::size_t messages = 0;              // announcement, bids or refusals, requests and offers, award
};

// Announces a task to every participant, awards the cheapest valid bid, and settles every robot.
// A task id already open or held is refused (two auctioneers announcing the same id).
class Auctioneer {
 public:
  explicit Auctioneer(Market& market) : market_(market) {}
  // Robots in `excluded` are not asked (one that gave this task up; busy ones without multitasking).
  Result<AuctionOutcome> run(const TaskSpec& task, Time t, const std::set<std::string>& excluded = {});
  // The coalition holding each task (awarded and not released).
  const std::map<std::string, Bid>& awarded() const { return awarded_; }
  // Gives a task up: every member releases it.
  void release(const std::string& task_id, Time t);

 private:
  Market& market_;
  std::map<std::string, Bid> awarded_;
};

// A bid's cost must be a finite, non-negative number.
bool valid_cost(double cost);

}  // namespace comutar
