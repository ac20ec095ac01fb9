// How long to wait for an answer, learnt from the answers that came: the smoothed response time
// and its mean deviation (the estimator TCP uses for its retransmission timeout, RFC 6298), and a
// wait of srtt + 4 x rttvar kept between a floor (the configured window: never shorter than the
// user asked) and a ceiling (a silent peer must not stall a round for long). Packet loss delays
// answers through retransmission: the wait grows with the delays measured, and shrinks again
// when they do. Not thread-safe: its owner locks.
#pragma once

#include <cstddef>

namespace comutar {

class ResponseTime {
 public:
  // One measured delay, in seconds (negative ones are ignored).
  void observe(double seconds);
  // srtt + 4 rttvar within [floor, ceiling]; the ceiling until an answer was measured (a
  // conservative start, as TCP's initial timeout: the first rounds of a run, under loss, are
  // the ones whose answers are slowest, while discovery is still under way).
  double wait(double floor, double ceiling) const;
  std::size_t samples() const { return samples_; }
  double smoothed() const { return srtt_; }
  double deviation() const { return rttvar_; }

 private:
  double srtt_ = 0.0;
  double rttvar_ = 0.0;
  std::size_t samples_ = 0;
};

}  // namespace comutar
