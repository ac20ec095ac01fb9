// What marking a plugin hook costs (PluginWatch::Scope, issue #17 item 4): every hook a robot calls
// goes through it, a score_motion() for each of the ~225 candidate motions of each control tick.
// Baseline in the same run: the same virtual call without the mark.
//   plugin_watch_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "robot/plugin_watch.hpp"

namespace {

struct Hook {
  virtual ~Hook() = default;
  virtual double score(double x) const = 0;
};
struct Score final : Hook {
  double score(double x) const override { return x * 0.5 + 1.0; }
};

std::unique_ptr<Hook> make_hook() { return std::make_unique<Score>(); }

void BM_HookCall(benchmark::State& state) {
  const auto hook = make_hook();
  double x = 0.0;
  for (auto _ : state) {
    x = hook->score(x);
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_HookCall);

void BM_WatchedHookCall(benchmark::State& state) {
  const auto hook = make_hook();
  const std::string holder = "r1/avoid";
  double x = 0.0;
  for (auto _ : state) {
    comutar::PluginWatch::Scope in_hook(holder, "score_motion", false);
    x = hook->score(x);
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_WatchedHookCall);

}  // namespace

BENCHMARK_MAIN();
