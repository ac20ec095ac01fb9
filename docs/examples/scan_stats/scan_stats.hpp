// scan_stats: an example action plugin. It consumes range-data, accomplishes "inspect-scans"
// tasks by watching for returns closer than a clearance, and needs a little CPU. The class is in
// a header so that its test (scan_stats_test.cpp) can drive it without a robot; scan_stats.cpp
// registers it.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <comutar/comutar.hpp>

namespace scan_stats {

using namespace comutar;

class ScanStats final : public Action {
 public:
  // Everything the framework needs to know, declared once.
  static ActionManifest manifest() {
    return {
        .name = "scan_stats",
        .description = "counts scans whose nearest return is closer than a clearance",
        .inputs = {{"scan", "range-data", "scans to inspect"}},
        .outputs = {},
        .tasks = {"inspect-scans"},
        .params = {ParamSpec::number("clearance", 0.5, 0.0, 100.0, "m", "a closer return is a close call"),
                   ParamSpec::integer("scans_wanted", 100, 1, 1000000, "scans that complete the task"),
                   ParamSpec::number("cpu", 0.02, 0.0, 8.0, "cores", "processing")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "processing"}},
    };
  }

  // Parameters are read once, here: the robot manifest's, overridden by a task's when the
  // instance is configured for an auction.
  Status configure(ActionContext& ctx) override {
    clearance_ = ctx.params().number("clearance");
    wanted_ = static_cast<double>(ctx.params().integer("scans_wanted"));
    return {};
  }

  Status step(ActionContext& ctx) override {
    auto scan = ctx.input_as<RangeData>("scan");
    if (!scan || scan->stamp <= last_stamp_) return {};  // nothing new
    last_stamp_ = scan->stamp;
    ++scans_;
    const bool close = std::any_of(scan->ranges.begin(), scan->ranges.end(), [&](float r) {
      return r >= scan->range_min && r <= scan->range_max && r < clearance_;
    });
    if (close) {
      ++close_calls_;
      ctx.log(LogLevel::kWarn, "return closer than " + std::to_string(clearance_) + " m");
    }
    return {};
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", ctx.params().number("cpu"))};
  }

  double cost_estimate(const TaskSpec& /*task*/, const ActionContext& ctx) const override {
    return ctx.params().number("cpu");
  }

  double progress() const override { return std::min(1.0, static_cast<double>(scans_) / wanted_); }

  long close_calls() const { return close_calls_; }

 private:
  double clearance_ = 0.5;
  double last_stamp_ = -1.0;
  long scans_ = 0;
  long close_calls_ = 0;
  double wanted_ = 100.0;
};

}  // namespace scan_stats

