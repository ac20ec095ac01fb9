// Simulator speed: real-time factor of the headless simulator, lasers scanning every step.
//   sim_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// The real-time factor is simulated seconds per wall second (counter `rtf`).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "comutar/sim/simulator.hpp"

namespace {

using namespace comutar;

// 50 m x 50 m, or larger for more than 100 robots (5 m apart, `per_row` to a row).
sim::WorldSpec warehouse(int per_row) {
  const double side = 5.0 * std::max(10, per_row);
  sim::WorldSpec w{"bench", -25, -25 + side, -25, -25 + side, {}, {}, false};
  for (int i = 0; i < 20; ++i) {
    sim::Obstacle o;
    o.id = "o" + std::to_string(i);
    o.shape = i % 2 ? sim::Obstacle::Shape::kBox : sim::Obstacle::Shape::kCircle;
    o.x = -22 + 2.3 * i;
    o.y = (i % 3 - 1) * 15.0;
    o.radius = 0.5;
    o.length = 1.5;
    o.width = 0.6;
    w.obstacles.push_back(o);
  }
  return w;
}

// `robots` robots driving in circles; each scans at `scan_every` steps (10 Hz at a 0.01 s step).
void BM_Simulate(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0));
  const int per_row = robots <= 100 ? 10 : static_cast<int>(std::ceil(std::sqrt(robots)));
  const double dt = 0.01;
  const int scan_every = 10;
  double simulated = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    sim::Simulator s(warehouse(per_row), dt, 1);
    std::vector<Devices> devices;
    for (int i = 0; i < robots; ++i) {
      sim::RobotSpec r;
      r.id = "r" + std::to_string(i);
      r.start = {-22.5 + 5.0 * (i % per_row), -22.5 + 5.0 * (i / per_row), 0.0};  // rows clear of the obstacles
      r.laser.beams = 181;
      r.laser.noise_stddev = 0.01;
      if (!s.add_robot(r).ok()) state.SkipWithError("placement failed");
      devices.push_back(s.devices(r.id));
      devices.back().drive->command(0.4, 0.3);
    }
    state.ResumeTiming();
    for (int step = 0; step < 1000; ++step) {  // 10 simulated seconds
      s.step();
      if (step % scan_every == 0) {
        for (auto& d : devices) benchmark::DoNotOptimize(d.range_sensor->scan(s.time()));
      }
    }
    simulated += s.time();
  }
  state.counters["rtf"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Simulate)->Arg(2)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
