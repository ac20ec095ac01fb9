// Coordination across processes (paper §III-D, Fig. 5): an action's demands on another robot's
// resources travel to that robot, which admits them into its own ledger and enforces them there
// (its motion control keeps to the ∩ of the position demands; its later admissions count the
// bandwidth). docs/coordination.md has the protocol.
//
// On the demanding side, `remote(owner)` is the DemandTarget a Robot reserves on: a check or a
// reservation is a request answered by the owner within `reply_timeout`; what is held is renewed
// every `refresh` with φ's current values. On the owning side, a worker thread answers requests
// under the robot's lock; demands not renewed for `lease`, or whose robot left the domain, are
// dropped and the holder told (revoke). A holder whose owner revokes or leaves fails the action
// that made the demand, and its task is re-auctioned as for any failed member.
#pragma once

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

#include "dataplane/data_plane.hpp"
#include "model/resource_ledger.hpp"
#include "model/sync.hpp"
#include "robot/robot.hpp"

namespace comutar {

struct DemandExchangeOptions {
  double reply_timeout = 0.5;  // s of wall time a check or reservation waits for the owner
  double lease = 3.0;          // s (node clock) the owner keeps demands that are not renewed
  double refresh = 0.5;        // s (node clock) between renewals of the demands we hold
};

class DemandExchange {
 public:
  using Clock = std::function<Time()>;
  struct Stats {
    std::size_t requests = 0;   // checks and reservations sent
    std::size_t timeouts = 0;   // of those, unanswered within reply_timeout
    std::size_t admitted = 0;   // reservations of others' demands on our ledger
    std::size_t refused = 0;    // checks and reservations we refused
    std::size_t revoked = 0;    // others' demands we dropped (lease, holder gone, no longer fitting)
    std::size_t lost = 0;       // our demands an owner revoked or lost by leaving
  };

  DemandExchange(DataPlane& plane, Robot& robot, Mutex& robot_mutex, const ResourceKindRegistry& kinds,
                 Clock clock, DemandExchangeOptions options = {});
  ~DemandExchange();
  DemandExchange(const DemandExchange&) = delete;
  DemandExchange& operator=(const DemandExchange&) = delete;

  // Where demands on `owner`'s resources go; null when no robot of that id is on the domain.
  // Call with the robot's lock held (from inside Robot).
  DemandTarget* remote(std::string_view owner);
  // Every control tick, with the robot's lock held: renews our demands, acts on revocations and
  // on owners that left, and drops others' demands whose lease ran out or whose robot left.
  void tick(Time t);
  // Stops answering and tells every holder of demands on us that they are dropped.
  void stop();

  // Holders of demands on our ledger that came from other robots.
  std::vector<std::string> guests() const;
  Stats stats() const;
  // One line per admission, refusal, revocation and loss, as they happen (any thread).
  void on_event(std::function<void(const std::string&)> callback);

 private:
  class RemoteLedger;
  struct Lease {
    Time renewed = 0;
    std::shared_ptr<std::vector<DemandMessage::Value>> values;  // what the ledger's φs return
  };

  void receive(const DemandMessage& m);
  void serve();
  struct Incoming;  // a request's demands as this ledger would hold them (demand_exchange.cpp)
  // Serving a request, on the worker thread with the robot's lock held.
  void handle(const DemandMessage& m) COMUTAR_REQUIRES(robot_mutex_);
  void handle_release(const DemandMessage& m) COMUTAR_REQUIRES(robot_mutex_);
  void handle_update(const DemandMessage& m, const Incoming& in, Time t) COMUTAR_REQUIRES(robot_mutex_);
  void answer(const DemandMessage& m, Incoming& in, Time t) COMUTAR_REQUIRES(robot_mutex_);  // a check or a reservation
  // Drops it here and tells the holder.
  void revoke_guest(const std::string& holder, const std::string& reason) COMUTAR_REQUIRES(robot_mutex_);
  void send_revoke(const std::string& holder, const std::string& reason);
  Result<DemandMessage> ask(DemandMessage request);
  void send(const DemandMessage& m);
  void event(const std::string& line);
  std::set<std::string> live_robots() const;

  DataPlane& plane_;
  Robot& robot_;
  Mutex& robot_mutex_;
  const ResourceKindRegistry& kinds_;
  Clock clock_;
  DemandExchangeOptions options_;
  std::string id_;

  // Under robot_mutex_: the proxies (never destroyed while the robot lives, it points at them),
  // the leases of guests on our ledger, the next renewal.
  std::map<std::string, std::unique_ptr<RemoteLedger>, std::less<>> remotes_ COMUTAR_GUARDED_BY(robot_mutex_);
  std::map<std::string, Lease> guests_ COMUTAR_GUARDED_BY(robot_mutex_);
  Time next_refresh_ COMUTAR_GUARDED_BY(robot_mutex_) = 0;

  // The exchange's own state, shared by the caller's thread, the worker and DDS threads; never
  // held while the robot's lock is taken or a message is sent.
  mutable Mutex mutex_;
  std::condition_variable cv_;
  // request id -> reply
  std::map<std::string, std::optional<DemandMessage>> pending_ COMUTAR_GUARDED_BY(mutex_);
  std::deque<DemandMessage> inbox_ COMUTAR_GUARDED_BY(mutex_);  // requests to serve
  // of our demands, acted on in tick()
  std::vector<DemandMessage> revocations_ COMUTAR_GUARDED_BY(mutex_);
  std::uint64_t next_request_ COMUTAR_GUARDED_BY(mutex_) = 0;
  bool stopping_ COMUTAR_GUARDED_BY(mutex_) = false;
  Stats stats_ COMUTAR_GUARDED_BY(mutex_);
  std::function<void(const std::string&)> on_event_ COMUTAR_GUARDED_BY(mutex_);
  std::thread worker_;
};

}  // namespace comutar
