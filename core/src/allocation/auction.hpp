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
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "model/sync.hpp"
#include "robot/robot.hpp"

namespace comutar {

struct Bid {
  std::string task_id;
  std::string bidder;                  // robot id
  std::string instance;                // the action that accomplishes the task
  std::vector<std::string> coalition;  // "<robot>/<instance>", every member holding a reservation
  double cost = 0.0;                   // total cost of the members (Alg. 1)
  std::string round;                   // the auction round it answered (over DDS)
  // False for an alternative in a joint round: a bid the robot holds nothing for, whose chain is
  // admitted again (and may be refused) when it wins.
  bool held = true;
};

// A producer on another robot, offered for one input of a bidder's chain.
struct ProducerOffer {
  std::string robot, instance, port, type;
  std::vector<std::string> coalition;  // the producer's own chain (and beyond)
  double cost = 0.0;
};

class Market;

// What one robot said to an announcement: a bid, or why not.
struct BidAnswer {
  std::string robot;
  std::optional<Bid> bid;
  std::string why;  // when there is no bid
};
// A robot's bid, or why there is none.
inline void set_answer(BidAnswer& a, Result<Bid> bid) {
  if (bid) {
    a.bid = std::move(*bid);
  } else {
    a.why = bid.error().message();
  }
}

// What one candidate chain took from other robots (their producers' offers, and the inputs here
// they feed), so that it can be given back; `cost` is what the borrowed producers' chains cost.
struct BorrowedInputs {
  std::vector<ProducerOffer> offers;
  std::vector<std::pair<std::string, std::string>> feeds;  // (instance, port) on this robot
  double cost = 0.0;
};

// One robot's side of the auction. In the distributed mode its calls come from several threads
// (one per auction or request under way): `robot_mutex` is the lock that guards the robot (its
// control loop holds it too); it is released while the participant waits for other robots'
// answers, and instances being evaluated are kept from concurrent evaluations. Without one (the
// embedded runtime, one thread), the same code runs with a lock that does nothing.
class AuctionParticipant {
 public:
  explicit AuctionParticipant(Robot& robot) : robot_(&robot), id_(robot.id()) {}
  AuctionParticipant(Robot& robot, Mutex& robot_mutex) : robot_lock_(&robot_mutex), robot_(&robot), id_(robot.id()) {}
  // The robot, used only under its lock (the participant's calls take it).
  Robot& robot() COMUTAR_REQUIRES(robot_lock_) { return *robot_; }
  OptionalMutex& robot_lock() COMUTAR_RETURN_CAPABILITY(robot_lock_) { return robot_lock_; }
  const std::string& id() const { return id_; }
  // The newest sample of the robot's output `instance`/`port` (an input fed from it), under its lock.
  std::optional<Sample> latest(const std::string& instance, const std::string& port);

  // Alg. 1 on this robot: the cheapest complete coalition one of its idle actions can form for
  // `task`, with every member's resources reserved until settle(); nullopt when none can.
  // `round` names the auction round (over DDS, its announcement's id): a task id announced by
  // two auctioneers is held once, and each round's award settles only what was held for it.
  // The error says why not.
  Result<Bid> bid(const TaskSpec& task, Market& market, Time t, int depth, const std::string& round = {});
  // A joint round (several tasks announced together): one answer per task, in the order given.
  // Tasks are taken in the order of this robot's own costs; each is bid for as bid() does,
  // holding its coalition, as long as an idle action remains to do it. A task this robot could
  // do alone with an action already held for a cheaper one gets an alternative (`held` false):
  // its cost, with nothing reserved. The auctioneer awards each action at most one task.
  std::vector<BidAnswer> bid_round(const std::vector<TaskSpec>& tasks, Market& market, Time t, const std::string& round);
  // The outcome of a joint round for this robot: every task is settled as settle() does, and an
  // alternative of this robot that won is admitted again and started (or reported as failed).
  // Returns, per task id, the members on this robot that could not start.
  std::map<std::string, std::vector<std::string>> settle_round(
      const std::vector<std::pair<std::string, std::optional<Bid>>>& awards, Time t, const std::string& round);
  // The cheapest chain cost one of its idle actions would bid for `task`, holding nothing and
  // asking no other robot: a chain of its own admitted and released again, a chain needing other
  // robots' data costed without them; nullopt if none.
  std::optional<double> estimate(const TaskSpec& task, Time t);
  // The cheapest chain one idle action of this robot forms for `task` with its own producers,
  // admitted and released again: an alternative (its cost, nothing reserved, `held` false);
  // nullopt when none can.
  std::optional<Bid> quote(const TaskSpec& task, Time t);
  // The cheapest chain cost of its idle actions from their members' estimates, nothing admitted
  // (a chain needing other robots' data, whose inputs are not connected yet): estimate() when
  // there is no quote.
  std::optional<double> unadmitted_estimate(const TaskSpec& task, Time t);
  // A single-task round answered with `bid()`; when that holds nothing (the action is held for
  // a task announced with it), with `quoted` instead, kept for take_alternative().
  Result<Bid> bid_or_alternative(const TaskSpec& task, Market& market, Time t, const std::string& round,
                                 const std::optional<Bid>& quoted);
  // Whether an unsettled bid or offer of this robot holds `instance` (its auction not yet decided).
  bool held_tentatively(const std::string& instance) const;
  // The award of a single-task round to this robot's alternative: admitted again and started, or
  // the members that could not start (its action won another task meanwhile, or it never quoted).
  std::vector<std::string> take_alternative(const std::string& task_id, const Bid& won, Time t,
                                            const std::string& round);
  // Can this robot produce `type` for `task` (its producer's chain admitted, tentatively)?
  // `from_action`, when not empty, restricts the producer to instances of that action.
  Result<ProducerOffer> offer(const std::string& type, const std::string& from_action, const std::string& task_id,
                              Market& market, Time t, int depth, const std::string& round = {});
  // The auction's outcome for this robot: the winner's members activate; everything else this
  // robot holds for the task is released. Returns the members of the winner on this robot that
  // could not start (empty when all did, or none is here).
  // An empty `round` settles whatever is held for the task.
  std::vector<std::string> settle(const std::string& task_id, const std::optional<Bid>& winner, Time t,
                                  const std::string& round = {});
  // Releases what a task holds here (a task given up, a robot stopping, an offer not taken):
  // the instances released, and how many holders the robot's ledger keeps after it.
  struct Released {
    std::vector<std::string> instances;
    std::size_t holders_left = 0;
  };
  // With a `round`, only what is held for that round: a withdraw delivered late, or twice,
  // leaves a newer award of the same task alone.
  Released release_task(const std::string& task_id, Time t, const std::string& round = {});
  // Holds the task's members here still, or lets them go on (Robot::hold_still), when what is
  // held for the task is of `round`; false when it is not.
  bool hold_still(const std::string& task_id, const std::string& round, bool held);
  // Releases tentative reservations (bids and offers never settled: a lost award, an auctioneer
  // that died) held for longer than `max_age` seconds of wall time; returns how many.
  std::size_t expire_tentative(double max_age, Time t);
  // Releases tentative reservations held for any of `rounds` (rounds whose window passed with
  // no award heard); returns how many.
  std::size_t expire_rounds(const std::set<std::string>& rounds, Time t);
  // The tasks whose coalition runs members here: the task, the instance that accomplishes it
  // when this robot won it (empty when it only serves a teammate), and the members here.
  struct Running {
    TaskSpec task;
    std::string lead;
    std::vector<std::string> members;
    std::string round;  // the round that awarded it
  };
  std::vector<Running> running() const;

 private:
  struct Held {
    std::vector<std::string> instances;
    std::vector<std::pair<std::string, std::string>> feeds;  // inputs fed from other robots: (instance, port)
    bool settled = false;
    double since = 0.0;  // wall-clock seconds, for expire_tentative
    std::string round;   // the auction round it was offered in
    std::optional<TaskSpec> task;  // a bid's task (an offer only knows the task id)
    std::string lead;              // once won: the instance accomplishing the task here
  };
  friend class ParticipantLock;
  // Admits claimed `inst`'s chain for `task` with its missing inputs borrowed from other robots,
  // and returns its cost (its members' estimates and what it borrowed). When it cannot, gives
  // back what it took, drops the claim, and says why in `reason`.
  std::optional<double> admit_candidate(const std::string& inst, const TaskSpec& task, Market& market, Time t,
                                        int depth, const std::string& round, BorrowedInputs& borrowed,
                                        std::string& reason) COMUTAR_REQUIRES(robot_lock_);
  // Undoes a candidate: its chain released (when admitted), its inputs given back, its claim dropped.
  void drop_candidate(const std::string& inst, const std::string& task_id, Market& market,
                      const BorrowedInputs& borrowed, Time t, bool admitted) COMUTAR_REQUIRES(robot_lock_);
  OptionalMutex robot_lock_;  // the robot's lock, when other threads share the robot (none in process)
  Robot* const robot_ COMUTAR_PT_GUARDED_BY(robot_lock_);
  const std::string id_;
  // The participant's own book, shared by the threads its calls come from (short critical
  // sections, never held while the robot's lock is taken or other robots are asked).
  mutable Mutex state_mutex_;
  // by task id, or "<task>#<instance>" for an offer
  std::map<std::string, Held> held_ COMUTAR_GUARDED_BY(state_mutex_);
  // instances being evaluated by a bid or offer
  std::set<std::string> busy_ COMUTAR_GUARDED_BY(state_mutex_);
  // task id -> bids and offers being evaluated for it
  std::map<std::string, int> inflight_ COMUTAR_GUARDED_BY(state_mutex_);
  // tasks settled while evaluations were in flight
  std::set<std::string> stale_ COMUTAR_GUARDED_BY(state_mutex_);
  // tasks a bid is being evaluated for
  std::set<std::string> bidding_ COMUTAR_GUARDED_BY(state_mutex_);
  bool claim(const std::string& instance);
  void unclaim(const std::string& instance);
  // Records an evaluation for the task; finish() says whether the task was settled meanwhile
  // (its result came too late and must be given back).
  void start_evaluation(const std::string& task_id);
  bool finish_evaluation(const std::string& task_id);
  void hold(const std::string& key, Held h);
  // An alternative that won: admitted, started and held; the members that could not start.
  std::vector<std::string> take(const TaskSpec& task, const Bid& won, Time t, const std::string& round);
  struct Alternatives {
    std::vector<std::pair<TaskSpec, Bid>> quoted;
    double since = 0.0;  // wall-clock seconds, for expire_tentative
  };
  std::map<std::string, Alternatives> alternatives_;  // by round
};



// A request for a producer of `type` for a bidder's chain, `depth` levels below the announcement.
struct OfferRequest {
  std::string task_id, asker, type, from_action;
  int depth = 1;
  std::string round;  // the auction round the bidder's chain is for
};

// How the auction's messages travel: by direct calls (InProcessMarket) or over DDS (DdsMarket).
class Market {
 public:
  virtual ~Market() = default;
  // Asks every robot but the asker for a producer; the offers that came in time, each holding a
  // tentative reservation on its robot until it is released or settled.
  virtual std::vector<ProducerOffer> request_offers(const OfferRequest& request, Time t) = 0;
  // Gives an offer back: its robot releases what it holds for it.
  virtual void release_offer(const std::string& task_id, const ProducerOffer& offer, Time t) = 0;
  // Feeds a consumer's input from a producer's output (in process, or a data-plane connection).
  virtual std::shared_ptr<InputFeed> feed(const ProducerOffer& producer) = 0;
  // Auctioneer side: announces `task` to every robot not in `excluded` and returns their answers.
  virtual std::vector<BidAnswer> collect_bids(const TaskSpec& task, Time t, const std::set<std::string>& excluded) = 0;
  // Announces the outcome; every robot settles. Returns the winner's members that did not
  // start (refused, or their robot silent: dead).
  virtual std::vector<std::string> award(const std::string& task_id, const std::optional<Bid>& winner, Time t) = 0;
  // Every robot releases what it holds for the task (for that round only, when one is named).
  virtual void release_task(const std::string& task_id, Time t, const std::string& round) = 0;
  // A joint round: `tasks` announced together to every robot not in `excluded`, each robot
  // answering for all of them at once (AuctionParticipant::bid_round).
  struct RoundAnswers {
    std::string round;                          // the round's name (its message count's key)
    std::vector<std::vector<BidAnswer>> tasks;  // per task, in the order given: every robot's answer
  };
  virtual RoundAnswers collect_round(const std::vector<TaskSpec>& tasks, Time t, const std::set<std::string>& excluded) = 0;
  // Announces every task's outcome at once; returns, per task id, the winner's members that did not start.
  using Awards = std::vector<std::pair<std::string, std::optional<Bid>>>;
  virtual std::map<std::string, std::vector<std::string>> award_round(const std::string& round, const Awards& awards,
                                                                       Time t) = 0;
  // How deep coalition requests may go (each level gets a shorter deadline in the DDS market).
  int max_depth = 3;
  // Messages the auction of `task_id` has caused since it was announced (forgets them).
  virtual std::size_t take_message_count(const std::string& task_id) = 0;
};

// Every robot of an embedded runtime, reached by direct calls.
class InProcessMarket final : public Market {
 public:
  void add(AuctionParticipant* p) { participants_.push_back(p); }
  void remove(const std::string& robot);
  AuctionParticipant* find(const std::string& robot);
  std::vector<ProducerOffer> request_offers(const OfferRequest& request, Time t) override;
  void release_offer(const std::string& task_id, const ProducerOffer& offer, Time t) override;
  std::shared_ptr<InputFeed> feed(const ProducerOffer& producer) override;
  std::vector<BidAnswer> collect_bids(const TaskSpec& task, Time t, const std::set<std::string>& excluded) override;
  std::vector<std::string> award(const std::string& task_id, const std::optional<Bid>& winner, Time t) override;
  void release_task(const std::string& task_id, Time t, const std::string& round) override;
  RoundAnswers collect_round(const std::vector<TaskSpec>& tasks, Time t, const std::set<std::string>& excluded) override;
  std::map<std::string, std::vector<std::string>> award_round(const std::string& round, const Awards& awards,
                                                              Time t) override;
  std::size_t take_message_count(const std::string& task_id) override;

 private:
  std::vector<AuctionParticipant*> participants_;
  std::size_t rounds_ = 0;
  std::size_t messages_ = 0;  // one auction at a time in process
};

struct AuctionOutcome {
  std::string task_id;
  std::optional<Bid> winner;
  std::vector<Bid> bids;                 // valid bids received
  std::vector<std::string> refusals;     // robots that did not bid, and why
  std::size_t messages = 0;              // announcement, bids or refusals, requests and offers, award
                                         // (of the whole round, for a joint round)
  std::size_t round_tasks = 1;           // tasks in its round (more than one: a joint round)
};

// Announces a task to every participant, awards the cheapest valid bid, and settles every robot.
// A task id already open or held is refused (two auctioneers announcing the same id).
class Auctioneer {
 public:
  explicit Auctioneer(Market& market) : market_(market) {}
  // Robots in `excluded` are not asked (one that gave this task up; busy ones without multitasking).
  Result<AuctionOutcome> run(const TaskSpec& task, Time t, const std::set<std::string>& excluded = {});
  // Several tasks in one joint round: one announcement, one answer per robot, one award
  // (joint_award). One task is run(). Every outcome counts the whole round's messages.
  // An empty, repeated, open or allocated task id refuses the whole round.
  Result<std::vector<AuctionOutcome>> run_round(const std::vector<TaskSpec>& tasks, Time t,
                                                const std::set<std::string>& excluded = {});
  // Joint rounds of whatever is left, until every task is allocated, a round allocates none, or
  // `max_rounds` ran. Per task (in the order given) the outcome of the round that allocated it,
  // or of the last round it was in.
  struct Rounds {
    std::vector<AuctionOutcome> tasks;
    std::size_t rounds = 0;
    std::size_t messages = 0;  // of every round
    std::size_t allocated() const;
  };
  Result<Rounds> run_rounds(const std::vector<TaskSpec>& tasks, Time t, std::size_t max_rounds,
                            const std::set<std::string>& excluded = {});
  // The coalition holding each task (awarded and not released).
  std::map<std::string, Bid> awarded() const;
  // Gives a task up: every member releases what it holds for the round it was awarded in (or
  // for `round`, when given: a round the robots report and this auctioneer does not hold).
  void release(const std::string& task_id, Time t, const std::string& round = {});

 private:
  // Refuses an empty, repeated, open or allocated id; else marks every task open.
  Status open_tasks(const std::vector<TaskSpec>& tasks);
  // Forgets that the tasks are open and records their winners.
  void close_tasks(const std::vector<AuctionOutcome>& outs);
  // A winner whose members did not start holds nothing: the task is released everywhere.
  void void_unstarted(AuctionOutcome& out, const std::vector<std::string>& failed, Time t);
  Market& market_;
  mutable Mutex mutex_;  // several auctions may run at once (one thread each)
  std::set<std::string> open_ COMUTAR_GUARDED_BY(mutex_);
  std::map<std::string, Bid> awarded_ COMUTAR_GUARDED_BY(mutex_);
};

// A bid's cost must be a finite, non-negative number.
bool valid_cost(double cost);

// The award of a joint round: `bids[k]` are task k's valid bids. The cheapest bid of all is
// awarded first, then the cheapest that remains, and so on (ties: lower robot id, then earlier
// task); a bid whose lead action (bidder and instance) already won a task of the round is
// passed over. Per task, its winner or nullopt.
std::vector<std::optional<Bid>> joint_award(const std::vector<std::vector<Bid>>& bids);
// The award of one task: the cheapest bid that holds its coalition or, when none does, the
// cheapest alternative (a robot whose action is held for another task announced with it, which
// starts this one only if that one goes elsewhere). Ties: the lower robot id.
std::optional<Bid> single_award(const std::vector<Bid>& bids);

}  // namespace comutar
