#include "model/response_time.hpp"

#include <algorithm>
#include <cmath>

namespace comutar {

void ResponseTime::observe(double seconds) {
  if (!(seconds >= 0.0) || !std::isfinite(seconds)) return;
  if (samples_ == 0) {
    srtt_ = seconds;
    rttvar_ = seconds / 2;
  } else {
    constexpr double kAlpha = 1.0 / 8, kBeta = 1.0 / 4;  // RFC 6298's gains
    rttvar_ = (1 - kBeta) * rttvar_ + kBeta * std::abs(srtt_ - seconds);
    srtt_ = (1 - kAlpha) * srtt_ + kAlpha * seconds;
  }
  ++samples_;
}

double ResponseTime::wait(double floor, double ceiling) const {
  if (samples_ == 0) return std::max(floor, ceiling);
  return std::clamp(srtt_ + 4 * rttvar_, floor, std::max(floor, ceiling));
}

}  // namespace comutar
