// Robots on the simulator's clock (rt/clock, as ROS 2 nodes with use_sim_time): `comutar robot
// --use-sim-time` and `--sim-bridge`, and `comutar fleet --sim-bridge`, whose robots all step
// on the one clock of their process.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "dataplane/clock_topic.hpp"
#include "dataplane/data_plane.hpp"

namespace comutar::simhost {

// Every time heard on rt/clock moves `clock` on (never back). Waits up to `wait` seconds (wall
// clock) for the clock's writer, and errors without one; `stop` (if set) ends the wait early.
Status follow_clock(DataPlane& plane, std::shared_ptr<std::atomic<double>> clock, double wait, int domain,
                    const std::atomic<bool>* stop);

// Paces a control loop on the simulator's clock: a step whenever the clock has moved on by a
// control period. The world stands still on purpose while an auction round is open (up to its
// learnt window, 3 s at most, and a second), which under packet loss is several seconds; a clock
// still for 10 s means the simulator ended its run, or died (before it was first heard, the
// discovery wait counts if longer). Time this process did not run (SIGSTOP, a starved machine:
// polls more than 0.5 s apart) is not the simulator's silence: it goes on with the clock it
// hears next.
class SimTimePacer {
 public:
  SimTimePacer(double time_step, double discovery_wait) : time_step_(time_step), discovery_wait_(discovery_wait) {}
  // The time to step at, or nothing yet (after a 2 ms sleep); an error (what to say) once the
  // clock has stood still too long.
  Result<std::optional<double>> poll(double now);

 private:
  using Clock = std::chrono::steady_clock;
  double time_step_;
  double discovery_wait_;
  double stepped_ = -1.0;
  Clock::time_point last_tick_ = Clock::now();
  Clock::time_point last_poll_{};
};

}  // namespace comutar::simhost
