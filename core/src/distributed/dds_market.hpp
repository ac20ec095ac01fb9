// The auction over DDS (the distributed mode): every message of Alg. 1 is a sample on the topic
// of its role (dataplane/auction_messages.hpp, idl/comutar/msg/Auction.idl, docs/auction.md). A DdsMarket is
// one participant's end of it: an auctioneer (a CLI, a scenario runner, or a robot) collects bids through it, and a robot's
// DdsMarket answers announcements and coalition requests with its local AuctionParticipant.
//
// Rounds end in bounded time: an announcement is open for a bid window and a request `depth`
// levels down for half of it per level, and each closes early once every live robot (as the
// presence topic says) has answered. The windows adapt: the market measures how long answers
// take (bids, start reports, offers; late ones too) and waits srtt + 4 x rttvar of them, never
// less than the configured window and never more than `max_window_factor` times it: under packet
// loss, answers repaired by retransmission still count. Answers that come late are dropped, and a late offer is
// given back to its producer; tentative reservations that are never settled (a lost award, a dead
// auctioneer) are released after `hold_timeout`.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "allocation/auction.hpp"
#include "model/response_time.hpp"
#include "model/sync.hpp"
#include "dataplane/data_plane.hpp"
#include "dataplane/query_service.hpp"
#include "allocation/task_supervisor.hpp"

namespace comutar {

struct DdsMarketOptions {
  double bid_window = 1.0;    // s an announcement stays open at least (if not every robot answered)
  double award_window = 1.0;  // s the winner's members have at least to say they started
  double max_window_factor = 3.0;  // learnt windows stay within this many times the configured ones
  double hold_timeout = 10.0; // s after which a tentative reservation never settled is released
  double stale_after = 1.0;   // s (robot clock) an active producer may output nothing before it counts as failed
  double first_output = 10.0; // s (robot clock) one may take to output its first sample (a feed across robots: discovery)
  double gather = 0.001;      // s a robot waits for announcements arriving together before it ranks them
  // A robot answers a single-task announcement it cannot bid for because its action is held for
  // another of those gathered with it by the quote it made while idle (docs/auction.md); false: a refusal.
  bool alternatives = true;
  std::size_t workers = 4;    // threads evaluating offers for other robots' chains at once (a robot side)
  // Put before the number of every round and request id this end makes ("<id>/<prefix><n>"): an
  // auctioneer that restarts under the same id must not reuse the ids robots have seen closed.
  std::string round_prefix{};
  // Auctioneer side, fencing: s (wall clock) a holder keeps a holding whose reports go
  // unacknowledged here, and a task waits after its last acknowledgement before it is awarded
  // again. 0: no leases (nothing acknowledged, nothing fenced). The market's own default is
  // none (an auctioneer such as `comutar announce` supervises nothing); a dispatcher's is
  // kDefaultHolderLease.
  double holder_lease = 0.0;
  // Auctioneer side: a robot that let this many rounds in a row close at their window without an
  // answer is no longer waited for (an answer it sends while a round is open is still taken),
  // except in a few rounds spread ever wider (the 2nd, 4th, 8th, ... after, then every 64th), until
  // it answers again. A participant that announces a presence and never answers would otherwise
  // stretch every round to its window (#17). 0: every live robot is always waited for.
  unsigned silent_rounds = 3;
};

class DdsMarket final : public Market {
 public:
  using Clock = std::function<double()>;
  // `id` names this end (a robot id, or an auctioneer's). `local`, when given, is this process's
  // robot, which then answers announcements and requests; `queries` connects the inputs it
  // borrows from other robots. `clock` is the time given to the robot (the simulator's).
  DdsMarket(DataPlane& plane, std::string id, AuctionParticipant* local, QueryService* queries, Clock clock,
            DdsMarketOptions options = {});
  ~DdsMarket() override;
  DdsMarket(const DdsMarket&) = delete;
  DdsMarket& operator=(const DdsMarket&) = delete;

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

  // How long a request `depth` levels below the announcement stays open.
  double window_at(int depth) const;
  // What the market waits now for bids and for start reports (learnt from the answers).
  double bid_window() const;
  double award_window() const;
  // The robots on the domain now (their presence announcements).
  std::set<std::string> live_robots() const;

  // A robot's report on a task it runs members of (a ProgressMessage, twice a second).
  struct Report {
    std::string robot, lead;       // lead: the instance accomplishing the task (empty: a helper)
    double progress = -1.0;        // of the lead; -1 from a helper
    std::string remaining_json;    // what is left if the lead gives up
    std::vector<std::string> failed;  // members on that robot that failed
    double received = 0.0;         // this market's clock when it came
    std::chrono::steady_clock::time_point received_wall;  // and the wall clock's
    std::string round;             // the round whose coalition it reports on
    std::vector<std::string> active;  // every active instance of the robot when it reported
    std::uint32_t seq = 0;         // the robot's count of its reports
    WindowCounts window;           // its last dynamic window
    MotionState motion;            // stalls, why it stopped, how long it has not got anywhere
  };
  // Robot side: stops every task the local robot runs members of and releases what they hold,
  // saying why (one event line each); returns their ids. A robot that was cut off or paused
  // past its lease does this before it moves again (RobotNode::resumed_after).
  std::vector<std::string> let_go_of_tasks(const std::string& why, Time t);
  // Robot side: reports every task the local robot runs members of.
  void report_progress(Robot& robot, Time t);
  // Robot side: holds still every holding whose lease lapsed, and lets one whose lease was
  // renewed go on (docs/auction.md, fencing): a supervising auctioneer with a holder lease
  // acknowledges the reports on a holding it has this robot run, each acknowledgement good for
  // the lease (wall clock) from when the report was sent; a robot that hears none for that long
  // may be cut off, and the task be another robot's by now, or its supervisor be restarting.
  // Call it before every step that moves the robot: it also records the step's clock. Returns
  // the tasks held still.
  std::vector<std::string> before_step(Time t);
  // Auctioneer side (the supervisor): `holder`'s coalition is intact, or not any more. Reports
  // on a confirmed holding are acknowledged; once it is not, no longer.
  void confirm_holding(const Bid& holder, bool intact);
  // Auctioneer side: whether a holding of `task_id` awarded or acknowledged here may still be
  // held by a robot that does not know it lost it (a lease granted less than holder_lease ago,
  // and, once withdrawn, its lead's robot has not reported since that the lead is inactive): no
  // other robot is to be awarded the task before.
  bool fenced(const std::string& task_id) const;
  static constexpr double kMaxHolderLease = 60.0;  // s: a longer one in an acknowledgement is cut to it
  // Auctioneer side: the newest report from `robot` on `task_id`.
  std::optional<Report> report(const std::string& task_id, const std::string& robot) const;
  // How long (mission seconds) `robot` may go without a report before it counts as stopped:
  // `floor`, or longer when its reports have come irregularly (learnt from the gaps between
  // them, as the windows are), and never less than kReportSilence of wall-clock time.
  double report_silence(const std::string& robot, double floor) const;
  // Mission seconds per wall-clock second, as this market's clock has gone over the last few
  // seconds (a simulator run at --speed 4: about 4); 1 until measured. Delays on the network
  // are wall-clock time: every silence this market judges in mission time is at least
  // kNetworkSilence x pace(), so that a faster simulation does not shrink what the network
  // is allowed (a reliable sample lost at 30 % loss is repaired within a few tenths of a second).
  double pace() const;
  static constexpr double kNetworkSilence = 1.0;  // s, wall clock: a stream's silence
  // Reports are reliable and in order: one lost at 30 % loss holds those behind it until it is
  // repaired, which took more than 1 s about once a minute (a healthy holder re-formed away).
  static constexpr double kReportSilence = 2.0;  // s, wall clock
  // A feed made for a new coalition needs its endpoints discovered first, which Fast DDS 2.9
  // repairs once a second per lost message: its first sample has at least this much wall clock
  // (first_output, in mission time, counts less at --speed 4).
  static constexpr double kFirstOutputSilence = 5.0;  // s, wall clock
  // The newest report of any kind from `robot` (what runs there), if any came.
  std::optional<Report> latest_report(const std::string& robot) const;
  // Rounds another auctioneer announced and has not awarded yet (one it abandoned counts until
  // its bid window and a second more have passed): what a simulator waits for, so that a run
  // does not depend on how long auctions take.
  std::size_t open_rounds() const;

  struct Stats {
    std::size_t stray = 0;            // answers for no open round: late, or for an unknown task
    std::size_t late_offers_released = 0;
    std::size_t undecodable = 0;      // announcements whose parameters could not be read
    std::size_t overheard = 0;        // messages for another participant that reached this one
  };
  Stats stats() const;
  // What happens to the local robot (tasks won, members that could not start), one line each;
  // called on the market's thread.
  void on_event(std::function<void(const std::string&)> callback);

 private:
  enum class Exchange { kBids, kStarts, kOffers };
  struct Collector {
    Exchange kind = Exchange::kBids;
    std::chrono::steady_clock::time_point opened;
    std::set<std::string> answered;  // senders
    std::vector<AuctionMessage> answers;
    // Notified at each answer (under the market's mutex_): only the thread waiting for this
    // exchange wakes, not every auction open at once.
    std::condition_variable changed;
  };
  using Expected = std::function<std::set<std::string>()>;
  std::shared_ptr<Collector> open(const std::string& key, Exchange kind);
  // The learnt wait for an exchange: within [floor, floor x max_window_factor].
  double learnt_window(Exchange kind, double floor) const;
  // An answer `c` received now: its delay teaches the exchange's wait.
  void measure(Exchange kind, std::chrono::steady_clock::time_point opened) COMUTAR_REQUIRES(mutex_);
  // Waits until every expected sender answered or the window passed; closes the round.
  std::vector<AuctionMessage> wait(const std::string& key, const std::shared_ptr<Collector>& c, double window,
                                   const Expected& expected);
  // Announces (a round's collector `c` is open) and waits for every live robot not excluded.
  std::vector<AuctionMessage> announce_and_wait(AnnounceMessage announce, const std::shared_ptr<Collector>& c,
                                                const std::set<std::string>& excluded);
  // Live robots, not excluded, that did not answer round `c` (reported as "no answer within").
  std::vector<std::string> silent(const Collector& c, const std::set<std::string>& excluded) const;
  // The live robots a round waits for: not `excluded`, not silent for options_.silent_rounds.
  std::set<std::string> waited_for(const std::set<std::string>& excluded) const;
  // After a round closed: who answered it and who let it close without a word.
  void note_silence(const Collector& c, const std::set<std::string>& excluded);
  static std::string no_answer(double window);
  // Sends an award and waits for a start report from every live robot of the coalition(s).
  std::vector<AuctionMessage> award_and_wait(AwardMessage award, const std::set<std::string>& robots);
  void receive(const AuctionMessage& m);
  // The robot's side (dds_market_robot.cpp).
  void handle(const AuctionMessage& m);  // on the serial thread
  std::vector<std::optional<Bid>> rank_by_estimate(std::vector<AnnounceMessage>& batch) const;
  void answer_announce(const AnnounceMessage& m, const std::optional<Bid>& quoted);
  void answer_round(const AnnounceMessage& m);
  void settle_award(const AwardMessage& award);
  void take_waiting_alternatives();
  void confirm_award(const AwardMessage& m, std::vector<std::string> failed);
  void settle_round(const AwardMessage& award);
  bool in_coalition(const std::vector<std::string>& members) const;
  bool closed(const std::string& auction_id) const;  // awarded already (a robot side)
  void report_event(const std::string& line);
  // "task T (round): in the coalition of <lead>, started" (or what could not start).
  void report_started(const std::string& task, const std::string& round, const std::string& lead,
                      const std::vector<std::string>& failed);
  void answer_request(const RequestMessage& m);
  void send(AuctionMessage m) COMUTAR_EXCLUDES(mutex_);
  void note_answer(const AuctionMessage& m) COMUTAR_EXCLUDES(mutex_);
  void settle_lease(const std::string& task_id, const std::string& round, double lease) COMUTAR_EXCLUDES(mutex_);
  // Waits (at most `window`) until every live robot's reader of `out` is matched with our writer
  // and its writer of `back` (where it answers) with our reader: a robot just discovered on the
  // presence topic would otherwise miss what we send, or its answer would be lost.
  void wait_for_peers(AuctionTopic out, AuctionTopic back, double window) const;
  // The steady-clock instant `seconds` from now: the end of a window.
  static std::chrono::steady_clock::time_point after(double seconds);
  void serial_loop();
  void pool_loop();
  void announce_loop();
  void standstill_loop();
  std::vector<std::string> hold_lapsed_holdings() COMUTAR_EXCLUDES(mutex_);
  void send_reports(std::vector<ProgressMessage> reports, Time t) COMUTAR_EXCLUDES(mutex_);
  void post(std::function<void()> job);
  bool book_report(const AuctionMessage& m, std::optional<AuctionMessage>& reply) COMUTAR_REQUIRES(mutex_);
  bool stale_round(const std::string& task_id, const std::string& round) COMUTAR_REQUIRES(mutex_);
  bool let_go(const AuctionParticipant::Running& r, const std::string& why, Time t);

  DataPlane& plane_;
  std::string id_;
  AuctionParticipant* local_;
  QueryService* queries_;
  Clock clock_;
  DdsMarketOptions options_;

  // The market's book: rounds open here and their answers, reports, counters. Short critical
  // sections from any thread; never held while sending or while the robot's lock is taken.
  mutable Mutex mutex_;
  std::map<std::string, std::shared_ptr<Collector>> collectors_ COMUTAR_GUARDED_BY(mutex_);
  std::map<std::string, unsigned> silent_for_ COMUTAR_GUARDED_BY(mutex_);  // robot -> rounds in a row unanswered
  // Collectors closed in the last 30 s: an answer that comes late still teaches its delay.
  std::map<std::string, std::pair<Exchange, std::chrono::steady_clock::time_point>> closed_ COMUTAR_GUARDED_BY(mutex_);
  std::array<ResponseTime, 3> response_ COMUTAR_GUARDED_BY(mutex_);  // by Exchange
  // task id -> messages seen, while auctioning it
  std::map<std::string, std::size_t> counts_ COMUTAR_GUARDED_BY(mutex_);
  // task id -> its round under way here
  std::map<std::string, std::string> auction_of_ COMUTAR_GUARDED_BY(mutex_);
  // (task, robot) -> newest
  std::map<std::pair<std::string, std::string>, Report> reports_ COMUTAR_GUARDED_BY(mutex_);
  std::map<std::string, std::chrono::steady_clock::time_point> open_rounds_ COMUTAR_GUARDED_BY(mutex_);  // id -> until
  // Rounds announced and not yet awarded -> when what was bid or offered in them is let go (the
  // window, as long again, and a second: an award lost or never sent).
  std::map<std::string, std::chrono::steady_clock::time_point> unawarded_ COMUTAR_GUARDED_BY(mutex_);
  std::map<std::string, Report> latest_ COMUTAR_GUARDED_BY(mutex_);  // robot -> newest of any kind
  std::map<std::string, ResponseTime> report_gaps_ COMUTAR_GUARDED_BY(mutex_);  // robot -> between reports
  struct PaceAnchor {
    std::chrono::steady_clock::time_point wall{};
    double mission = 0.0;
  };
  mutable PaceAnchor pace_from_ COMUTAR_GUARDED_BY(mutex_), pace_to_ COMUTAR_GUARDED_BY(mutex_);
  mutable double pace_ COMUTAR_GUARDED_BY(mutex_) = 1.0;
  std::set<std::string> closed_auctions_ COMUTAR_GUARDED_BY(mutex_);  // rounds awarded (a robot side)
  // Fencing. Robot side: its reports' send times by seq, and each holding's lease, (task,
  // round) -> until. Auctioneer side: confirmed holdings, (task, round) -> coalition robots, and
  // each task's fence (the last lease granted on it ends then).
  std::uint32_t report_seq_ COMUTAR_GUARDED_BY(mutex_) = 0;
  std::map<std::uint32_t, std::chrono::steady_clock::time_point> report_sent_ COMUTAR_GUARDED_BY(mutex_);
  struct Lease {
    std::chrono::steady_clock::time_point until;
    double seconds = 0.0;
    bool lapsed = false;  // its task is held still
  };
  std::map<std::pair<std::string, std::string>, Lease> leases_ COMUTAR_GUARDED_BY(mutex_);
  // Robot side: its last reports, its clock then, when they were last sent, and the clock of
  // its last step (before_step).
  struct LastReports {
    std::vector<ProgressMessage> reports;
    Time t = 0.0;
    std::chrono::steady_clock::time_point sent{};
    Time stepped = 0.0;
  };
  LastReports last_reports_ COMUTAR_GUARDED_BY(mutex_);
  // (task, round) -> when this robot first bid or offered for it
  std::map<std::pair<std::string, std::string>, std::chrono::steady_clock::time_point> answered_
      COMUTAR_GUARDED_BY(mutex_);
  std::map<std::pair<std::string, std::string>, std::set<std::string>> confirmed_ COMUTAR_GUARDED_BY(mutex_);
  std::map<std::string, std::chrono::steady_clock::time_point> fences_ COMUTAR_GUARDED_BY(mutex_);
  struct Withdrawn {
    std::string robot, lead;  // the holding's lead, from its reports (empty: never heard)
    std::uint32_t seq = 0;    // its newest report on the holding when it was withdrawn
  };
  std::map<std::string, Withdrawn> withdrawn_ COMUTAR_GUARDED_BY(mutex_);  // task -> its last withdraw
  // (task, round) -> when a report on it was last answered by a withdraw (stale_round)
  std::map<std::pair<std::string, std::string>, std::chrono::steady_clock::time_point> rewithdrawn_
      COMUTAR_GUARDED_BY(mutex_);
  std::uint64_t next_ COMUTAR_GUARDED_BY(mutex_) = 1;
  Stats stats_ COMUTAR_GUARDED_BY(mutex_);
  std::function<void(const std::string&)> on_event_ COMUTAR_GUARDED_BY(mutex_);

  // Messages for the local robot are handled in arrival order on one thread; the evaluations
  // that wait on other robots (announcements, requests) go on to the pool.
  // Each queue wakes only the threads that take from it (a robot has seven): a message for the
  // serial thread does not wake the pool.
  Mutex queue_mutex_;
  std::condition_variable serial_changed_;    // serial_ (and stopping_)
  std::condition_variable announces_changed_; // announces_
  std::condition_variable requests_changed_;  // requests_: one pool thread each
  std::condition_variable stop_changed_;      // stopping_, for standstill_loop
  std::deque<AuctionMessage> serial_ COMUTAR_GUARDED_BY(queue_mutex_);
  // Announcements waiting for a bid. The bidding thread takes all that are waiting at once and
  // bids for them in the order of its own cost estimates: several auctions open at once then
  // draw bids from different robots instead of every robot bidding for the first one it heard.
  std::deque<AnnounceMessage> announces_ COMUTAR_GUARDED_BY(queue_mutex_);
  // Awards to alternatives of ours whose action is still held for a task bid for before: the
  // serial thread's own (take_waiting_alternatives), each until its deadline.
  struct WaitingAlternative {
    AwardMessage award;
    std::chrono::steady_clock::time_point until;
  };
  std::vector<WaitingAlternative> waiting_alternatives_;
  // offers and sends: never behind a bid that waits
  std::deque<std::function<void()>> requests_ COMUTAR_GUARDED_BY(queue_mutex_);
  bool stopping_ COMUTAR_GUARDED_BY(queue_mutex_) = false;
  std::vector<std::thread> threads_;
  struct Guard {  // DDS callbacks that outlive the market find it dead
    Mutex mutex;
    bool alive COMUTAR_GUARDED_BY(mutex) = true;
  };
  std::shared_ptr<Guard> guard_ = std::make_shared<Guard>();
};

// The distributed mode's view of a coalition for TaskSupervisor: members whose robot left the
// domain are gone; failures and progress come from the robots' reports, and a holder that has
// not reported for longer than stale_after (at least 2 s) is taken as stopped.
class DdsTaskObserver final : public TaskObserver {
 public:
  explicit DdsTaskObserver(DdsMarket& market) : market_(market) {}
  Status intact(const Bid& holder, Time t, double stale_after) override;
  bool fenced(const std::string& task_id) const override;
  std::optional<double> progress(const Bid& holder, Time t) override;
  Parameters remaining(const Bid& holder, const TaskSpec& task) override;
  std::size_t robots() const override { return market_.live_robots().size(); }

 private:
  Status check(const Bid& holder, Time t, double stale_after);
  DdsMarket& market_;
  struct Seen {
    double mission;
    std::chrono::steady_clock::time_point wall;
  };
  std::map<std::string, Seen> first_seen_;  // "<task>@<bidder>" -> when the holder was first watched
};

// Task parameters as the JSON text an announcement carries, and back.
std::string params_to_json(const Parameters& params);
Result<Parameters> params_from_json(const std::string& text);

}  // namespace comutar
