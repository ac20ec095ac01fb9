// A dispatcher's role among the dispatchers of its domain (dispatcher.hpp): active or hot
// standby, the beats that say it, and what a standby follows.
#include <algorithm>
#include <cmath>

#include "dispatch/dispatcher.hpp"
#include "dispatch/task_table.hpp"
#include "model/format.hpp"

namespace comutar {

bool Dispatcher::outranks(const DispatcherBeatMessage& other) const {
  if (options_.priority != other.priority) return options_.priority > other.priority;
  return options_.id < other.dispatcher;
}

bool Dispatcher::decide_role(double waited) {
  const auto now = std::chrono::steady_clock::now();
  std::vector<DispatcherBeatMessage> live;
  {
    MutexLock lock(mutex_);
    for (const auto& [name, peer] : peers_) {
      if (std::chrono::duration<double>(now - peer.heard).count() <= peer.beat.lease) live.push_back(peer.beat);
    }
  }
  const auto active_peer = std::find_if(live.begin(), live.end(), [](const auto& b) { return b.active; });
  if (active_) {
    for (const auto& b : live) {
      if (!b.active || outranks(b)) continue;
      active_ = false;
      supervising_ = false;
      say("steps down: " + b.dispatcher + " is active too and ranks higher; following it");
      return false;
    }
    return false;
  }
  // Listen first (discovery takes a moment: one that took over without hearing the active one
  // would have to step down again), then follow the active one if there is one.
  if (waited < std::max(options_.lease, options_.settle) || active_peer != live.end()) return false;
  if (std::any_of(live.begin(), live.end(), [&](const auto& b) { return !outranks(b); })) return false;
  if (Status s = restore(); !s.ok()) {
    failed_ = s;
    return false;
  }
  active_ = true;
  active_since_ = now;
  say("t=" + format_fixed(this->now()) + " is active (" + std::to_string(supervisor_->records().size()) + " task(s) in " +
      store_->file().string() + "; " + std::to_string(live.size()) + " standby(s) on the domain)");
  return true;
}

void Dispatcher::follow() {
  std::deque<TaskStatusMessage> batch;
  double active_epoch = 0.0;
  {
    MutexLock lock(mutex_);
    batch.swap(followed_);
    for (const auto& [name, peer] : peers_) {
      if (peer.beat.active) active_epoch = peer.beat.epoch;
    }
  }
  // One mission clock for the fleet: an empty store takes the active one's zero.
  if (active_epoch > 0 && std::abs(active_epoch - epoch_.load()) > 1e-3 && store_->count() == 0) {
    if (store_->adopt_epoch(active_epoch).ok()) epoch_ = active_epoch;
  }
  for (const TaskStatusMessage& s : batch) {
    const TaskRecord r = record_of(s);
    std::vector<std::pair<TaskRecord, TaskEvent>> steps;
    auto& mark = followed_to_[s.task_id];
    auto from = s.history.begin();
    for (auto it = s.history.begin(); it != s.history.end(); ++it) {
      if (it->t == mark.first && it->what == mark.second) from = std::next(it);
    }
    for (auto it = from; it != s.history.end(); ++it) steps.emplace_back(r, TaskEvent{s.task_id, it->t, it->what, it->detail});
    if (steps.empty()) steps.emplace_back(r, TaskEvent{s.task_id, s.updated, "followed", s.state});
    if (Status w = store_->write_all(steps); !w.ok()) {
      failed_ = w;
      return;
    }
    if (!s.history.empty()) mark = {s.history.back().t, s.history.back().what};
    MutexLock lock(mutex_);
    if (table_.count(s.task_id) == 0) table_order_.push_back(s.task_id);
    table_[s.task_id] = s;
  }
}

void Dispatcher::beat_loop() {
  const auto every = std::chrono::duration<double>(std::max(0.05, options_.lease / 6));
  for (;;) {
    DispatcherBeatMessage b{options_.id, active_.load(), options_.priority, options_.lease, epoch_.load()};
    (void)topics_->send_beat(b);
    MutexLock lock(mutex_);
    if (lock.wait_for(stop_changed_, every, [&] {
          mutex_.assert_held();
          return stopping_;
        })) {
      return;
    }
  }
}

Dispatcher::ExpectedRobots Dispatcher::expected_robots() const {
  ExpectedRobots out;
  const auto live = market_->live_robots();
  for (const std::string& id : options_.expect) {
    if (live.count(id) == 0) {
      out.unheard.push_back(id);
    } else if (!plane_.auction_matched(id)) {
      out.unmatched.push_back(id);
    }
  }
  return out;
}

bool Dispatcher::settled(double waited) const {
  if (waited < options_.settle) return false;
  if (waited >= options_.settle_max) return true;
  const ExpectedRobots expected = expected_robots();
  if (!expected.unheard.empty() || !expected.unmatched.empty()) return false;
  const auto live = market_->live_robots();
  for (const TaskRecord& r : supervisor_->records()) {
    if (r.state != TaskRecord::State::kRunning || !r.holder) continue;
    for (const std::string& m : r.holder->coalition) {
      if (live.count(m.substr(0, m.find('/'))) == 0) return false;
    }
  }
  return true;
}

void Dispatcher::reconcile() {
  const double t = now();
  const auto live = market_->live_robots();
  for (const TaskRecord& r : supervisor_->records()) {
    if (r.final() || r.state == TaskRecord::State::kRunning) continue;
    for (const std::string& robot : live) {
      auto rep = market_->report(r.spec.id, robot);
      if (!rep || t - rep->received > 1.0) continue;
      say("t=" + format_fixed(t) + " task " + r.spec.id + " still runs on " + robot + " (round " + rep->round +
          ") though it is " + state_name(r.state) + " here: released before it is announced again");
      auctioneer_->release(r.spec.id, t, rep->round);
      break;
    }
  }
}

}  // namespace comutar
