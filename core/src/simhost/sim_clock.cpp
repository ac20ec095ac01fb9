#include "simhost/sim_clock.hpp"

#include <algorithm>
#include <thread>

#include "model/format.hpp"

namespace comutar::simhost {

Status follow_clock(DataPlane& plane, std::shared_ptr<std::atomic<double>> clock, double wait, int domain,
                    const std::atomic<bool>* stop) {
  COMUTAR_ASSIGN_OR_RETURN(ClockTopic * topic, plane.clock());
  auto heard = std::make_shared<std::atomic<bool>>(false);
  COMUTAR_RETURN_IF_ERROR(topic->on_time([clock, heard](double t) {
    double seen = clock->load();
    while (t > seen && !clock->compare_exchange_weak(seen, t)) {
    }
    heard->store(true);
  }));
  // Until a time is heard, not only a writer matched: what the robot hears before (odometry)
  // would be stamped with a clock at 0, long stale once the clock comes (a robot started again
  // mid-run).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
  auto stopped = [stop] { return stop != nullptr && stop->load(); };
  while (!heard->load() && std::chrono::steady_clock::now() < give_up && !stopped()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (topic->writers() == 0 && !heard->load()) {
    return Error(ErrorCode::kNotFound, std::string("--use-sim-time: no clock on ") + kClockTopic + " on domain " +
                                           std::to_string(domain) + " (start the simulator first, or raise --wait)");
  }
  return {};
}

Result<std::optional<double>> SimTimePacer::poll(double now) {
  const auto wall = Clock::now();
  if (last_poll_ != Clock::time_point{} && wall - last_poll_ > std::chrono::milliseconds(500)) last_tick_ += wall - last_poll_;
  last_poll_ = wall;
  if (now < stepped_ + time_step_ - 1e-6) {
    constexpr double kStillFor = 10.0;
    const double patience = stepped_ > 0.0 ? kStillFor : std::max(kStillFor, discovery_wait_);
    if (wall - last_tick_ > std::chrono::duration<double>(patience)) {
      return Error(ErrorCode::kFailedPrecondition, stepped_ > 0.0 ? "the simulator's clock has stood still for 10 s: stopping"
                                                                : "the simulator's clock was not heard within " +
                                                                      format_number(patience) + " s: stopping");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return std::optional<double>{};
  }
  last_tick_ = Clock::now();
  stepped_ = now;
  return std::optional<double>{now};
}

}  // namespace comutar::simhost
