// The task service (`comutar dispatcher`, docs/dispatcher.md): the auctioneer and the task
// supervisor as a process of their own, with no simulator. It takes tasks at run time (over DDS,
// and through the same `handle` from the HTTP API), stores each and every step of its life
// before it acknowledges or acts on it (TaskStore), publishes the task table for late joiners,
// and, restarted on the same store, resumes: completed tasks stay completed, running ones are
// re-attached when their robots still report on them, and the rest are announced.
//
// Several dispatchers may share a domain, each with its own store: one is active (it answers
// requests and supervises), the others are hot standbys that follow its task table into their
// stores. Each says what it is five times a second (rt/comutar/dispatchers); a standby takes
// over when no active one has been heard for `lease` (the highest priority first, then the
// smaller name), and an active one that hears another active one of higher rank steps down
// (two sides of a partition both become active until it heals: docs/dispatcher.md).
//
// Threads: `run` (the caller's) owns the supervisor, the auctioneer and the table: it takes
// what the request thread queued, ticks the supervisor, writes and publishes every step; as a
// standby it writes what it follows. The request thread answers submissions (checked, stored,
// then acknowledged) and lists at once, and queues cancellations for `run`, which answers them
// once they are done; a standby answers nothing. The beat thread says what this one is. DDS
// threads only queue.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "allocation/task_supervisor.hpp"
#include "dataplane/data_plane.hpp"
#include "dispatch/task_store.hpp"
#include "distributed/dds_market.hpp"
#include "model/sync.hpp"

namespace comutar {

struct DispatcherOptions {
  std::string id = "dispatcher";
  SupervisionSpec supervision;
  DdsMarketOptions market;
  double period = 0.1;        // s between supervision ticks
  double settle = 2.0;        // s to hear the robots (presence, reports) before supervising a restored store
  double settle_max = 10.0;   // s to wait at most for the robots of restored coalitions to be on the domain
  std::size_t history = 32;   // newest steps each task table entry carries
  std::int32_t priority = 0;  // among standbys, the highest takes over first
  double lease = 1.0;         // s without a beat after which a dispatcher counts as gone
  bool log_steps = true;      // each stored step is also a log line
  // Mission time is the simulator's, the newest heard on rt/clock (0 until the first), and the
  // clock moving on is a supervision tick; otherwise wall-clock seconds since the store's epoch.
  bool sim_clock = false;
  // Robots to hear on the market before supervising (announcing anything), up to settle_max:
  // a fleet started together is auctioned to together, not to whichever robot discovery
  // brought first (under packet loss, seconds apart).
  std::vector<std::string> expect;
};

// One auction round of a task, as the supervisor settled it.
struct AuctionRecord {
  Time t = 0.0;
  std::string task_id, kind;
  AuctionOutcome outcome;
};

class Dispatcher {
 public:
  // Mission time in seconds: by default as DispatcherOptions::sim_clock says.
  using Clock = std::function<double()>;
  using Reply = std::function<void(const TaskReplyMessage&)>;

  // Restores the store's tasks and starts answering requests on `plane`'s task topics.
  static Result<std::unique_ptr<Dispatcher>> open(DataPlane& plane, std::unique_ptr<TaskStore> store,
                                                  DispatcherOptions options, Clock clock = {});
  ~Dispatcher();
  Dispatcher(const Dispatcher&) = delete;
  Dispatcher& operator=(const Dispatcher&) = delete;

  // Supervises until `stop` is set, or a step cannot be stored (the error: nothing more is done
  // that could not be written down).
  Status run(const std::atomic<bool>& stop);
  // Answers one request: `reply` is called once, at once for a submission or a list, from `run`
  // once a cancellation is done. Any thread.
  void handle(const TaskRequestMessage& request, Reply reply);
  // The table as last published (any thread).
  std::vector<TaskStatusMessage> table() const;
  // The newest auction rounds this dispatcher ran, oldest first (any thread): what the
  // dashboard's auction panel shows.
  static constexpr std::size_t kAuctionsKept = 50;
  std::vector<AuctionRecord> auctions() const;
  std::optional<TaskStatusMessage> status(const std::string& task_id) const;
  double now() const { return clock_(); }
  // Supervise now rather than at the next period (the clock moved on). Any thread.
  void wake();
  const std::string& id() const { return options_.id; }
  bool active() const { return active_.load(); }
  // What happens, one line each (the log): called from `run` and the request thread.
  void on_log(std::function<void(const std::string&)> callback);

 private:
  struct Cancel {
    TaskRequestMessage request;
    Reply reply;
  };
  Dispatcher(DataPlane& plane, std::unique_ptr<TaskStore> store, DispatcherOptions options, Clock clock);
  struct Peer {
    DispatcherBeatMessage beat;
    std::chrono::steady_clock::time_point heard;
  };
  // The supervisor, anew from the store (at open, and when a standby takes over).
  Status restore();
  // Active or standby, from what the other dispatchers say; true when this one just took over.
  bool decide_role(double waited);
  bool outranks(const DispatcherBeatMessage& other) const;
  // A standby writes the active one's table into its own store.
  void follow();
  void beat_loop();
  TaskReplyMessage submit(const TaskRequestMessage& request);
  // A submission of a stored task's id with its kind and parameters: a re-sent one.
  bool same_as_stored(const TaskEntry& entry) const;
  Result<TaskEntry> entry_of(const TaskRequestMessage& request);
  TaskReplyMessage reply_to(const TaskRequestMessage& request) const;
  // The reply given to a request id, answered again if the request comes again (the newest kept).
  void remember(const std::string& request_id, const TaskReplyMessage& reply);
  // A step in a task's table entry (the newest `history` of them); run's thread.
  void add_step(const std::string& task_id, TaskStatusMessage::Step step);
  void take_inbox();
  // Before supervising a restored store: heard the robots long enough?
  bool settled(double waited) const;
  // The --expect robots not on the market yet, and those on it but not matched on every
  // auction topic yet.
  struct ExpectedRobots {
    std::vector<std::string> unheard, unmatched;
  };
  ExpectedRobots expected_robots() const;
  // A task the store does not say runs, reported on by a robot that still runs it (a step lost
  // in a crash, or a withdrawal lost before discovery): its coalition lets go before it is
  // announced again, so no task runs in two coalitions.
  void reconcile();
  void step(const TaskRecord& record, const TaskEvent& event);
  void publish_changed();
  TaskStatusMessage status_of(const TaskRecord& record) const;
  void say(const std::string& line);
  void request_loop();

  DataPlane& plane_;
  TaskTopics* topics_ = nullptr;
  std::unique_ptr<TaskStore> store_;
  DispatcherOptions options_;
  Clock clock_;
  ClockTopic* clock_topic_ = nullptr;  // with sim_clock
  std::atomic<double> sim_time_{0.0};
  std::atomic<double> epoch_{0.0};  // of the clock, the store's (a standby's adopts the active one's)
  std::atomic<bool> active_{false};
  bool supervising_ = false;  // run's thread
  std::chrono::steady_clock::time_point active_since_{};  // run's thread
  std::map<std::string, std::pair<double, std::string>> followed_to_;  // run's thread: task -> newest step written
  std::unique_ptr<DdsMarket> market_;
  std::unique_ptr<Auctioneer> auctioneer_;
  std::unique_ptr<DdsTaskObserver> observer_;
  std::unique_ptr<TaskSupervisor> supervisor_;  // run's thread only
  Status failed_;                               // a step that could not be stored (run's thread)
  std::map<std::string, std::deque<TaskStatusMessage::Step>> history_;  // run's thread
  std::vector<std::string> changed_;                                   // run's thread

  mutable Mutex mutex_;  // the request queue, the inbox, the replies given, the table
  std::condition_variable requests_changed_;
  std::condition_variable inbox_changed_;
  std::condition_variable stop_changed_;  // the beat thread's wait  // a submission or cancellation for run: it need not wait for its tick
  std::deque<TaskRequestMessage> requests_ COMUTAR_GUARDED_BY(mutex_);
  struct Submitted {
    TaskEntry entry;
    double t = 0.0;  // when it was stored
  };
  std::deque<Submitted> submitted_ COMUTAR_GUARDED_BY(mutex_);  // stored, for run to add
  std::deque<Cancel> cancels_ COMUTAR_GUARDED_BY(mutex_);
  std::map<std::string, TaskReplyMessage> answered_ COMUTAR_GUARDED_BY(mutex_);  // request id -> reply
  std::deque<std::string> answered_order_ COMUTAR_GUARDED_BY(mutex_);
  std::deque<AuctionRecord> auctions_ COMUTAR_GUARDED_BY(mutex_);  // the newest kAuctionsKept rounds
  std::map<std::string, TaskStatusMessage> table_ COMUTAR_GUARDED_BY(mutex_);
  std::vector<std::string> table_order_ COMUTAR_GUARDED_BY(mutex_);  // task ids, as submitted
  std::size_t next_id_ COMUTAR_GUARDED_BY(mutex_) = 1;
  bool stopping_ COMUTAR_GUARDED_BY(mutex_) = false;
  bool woken_ COMUTAR_GUARDED_BY(mutex_) = false;
  std::function<void(const std::string&)> on_log_ COMUTAR_GUARDED_BY(mutex_);
  std::map<std::string, Peer> peers_ COMUTAR_GUARDED_BY(mutex_);  // other dispatchers, by name
  std::deque<TaskStatusMessage> followed_ COMUTAR_GUARDED_BY(mutex_);  // the active one's table, for a standby
  std::thread beat_thread_;
  // DDS callbacks that run while (or after) the dispatcher goes find it gone.
  struct Guard {
    Mutex mutex;
    bool alive COMUTAR_GUARDED_BY(mutex) = true;
  };
  std::shared_ptr<Guard> guard_ = std::make_shared<Guard>();
  Mutex submit_mutex_;  // one submission at a time: checked, named, stored
  std::thread request_thread_;
};

}  // namespace comutar
