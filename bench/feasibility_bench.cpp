// Position feasibility for one robot and one control tick: 15 x 15 = 225 (v, ω) samples, a
// 10-step horizon, 50 obstacles, their edges at least 1.2 m from the robot, or cluttered (0.1 m,
// and one right ahead that blocks some candidates). FCL (broad phase + narrow phase, and the pose's clearance that spares the checks of
// points nearer than it) against a baseline measured in the same run: exact 2-D circle/box
// tests over every obstacle, no broad phase. Arguments: obstacles, free radius in cm.
//   feasibility_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "feasibility/position_feasibility.hpp"

namespace {

using namespace comutar;

std::vector<ObstacleShape> scattered(int n, unsigned seed, double free_radius) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-10, 10);
  std::uniform_real_distribution<double> size(0.2, 0.8);
  std::vector<ObstacleShape> out;
  while (static_cast<int>(out.size()) < n) {
    ObstacleShape o;
    o.x = pos(rng);
    o.y = pos(rng);
    if (std::hypot(o.x, o.y) < free_radius + 0.8) continue;  // keep the robot's start free
    if (out.size() % 2 == 0) {
      o.kind = ObstacleShape::Kind::kCircle;
      o.radius = size(rng);
    } else {
      o.kind = ObstacleShape::Kind::kBox;
      o.length = 2 * size(rng);
      o.width = size(rng);
      o.theta = pos(rng) / 3;
    }
    out.push_back(o);
  }
  // Cluttered: one more right ahead of the robot (heading 0.3 rad), within the horizon's reach.
  if (free_radius < 0.5 && n > 0) out.front() = {ObstacleShape::Kind::kCircle, 0.7 * std::cos(0.3), 0.7 * std::sin(0.3), 0.2};
  return out;
}

double toward_goal(const MotionCandidate& c) { return -std::hypot(c.path.back().x - 8.0, c.path.back().y - 3.0); }

const KinematicLimits kLimits{};
DynamicWindowOptions window() {
  DynamicWindowOptions w;
  w.linear_samples = 15;
  w.angular_samples = 15;
  w.horizon_steps = 10;
  w.step = 0.1;
  return w;
}

void BM_FclFeasibility(benchmark::State& state) {
  PositionFeasibility f(0.25);
  f.set_obstacles(scattered(static_cast<int>(state.range(0)), 7, static_cast<double>(state.range(1)) / 100));
  const Region region = Region::box(-9, 9, -9, 9);
  std::size_t admissible = 0;
  for (auto _ : state) {
    auto r = f.evaluate({0, 0, 0.3}, 0.3, 0.1, kLimits, window(), region, toward_goal);
    admissible = r.admissible;
    benchmark::DoNotOptimize(r);
  }
  state.counters["admissible"] = static_cast<double>(admissible);
}
BENCHMARK(BM_FclFeasibility)->Args({0, 120})->Args({50, 120})->Args({50, 10})->Unit(benchmark::kMicrosecond);

// The baseline: the same window, integration and region test, with exact 2-D footprint tests
// against every obstacle at every step.
bool hits_2d(const std::vector<ObstacleShape>& obs, double r, double x, double y) {
  for (const ObstacleShape& o : obs) {
    if (o.kind == ObstacleShape::Kind::kCircle) {
      if (std::hypot(x - o.x, y - o.y) < r + o.radius) return true;
    } else {
      const double c = std::cos(-o.theta), s = std::sin(-o.theta);
      const double lx = c * (x - o.x) - s * (y - o.y), ly = s * (x - o.x) + c * (y - o.y);
      const double qx = std::clamp(lx, -o.length / 2, o.length / 2), qy = std::clamp(ly, -o.width / 2, o.width / 2);
      if (std::hypot(lx - qx, ly - qy) < r) return true;
    }
  }
  return false;
}

void BM_Exact2dBaseline(benchmark::State& state) {
  const auto obs = scattered(static_cast<int>(state.range(0)), 7, static_cast<double>(state.range(1)) / 100);
  const Region region = Region::box(-9, 9, -9, 9);
  const DynamicWindowOptions w = window();
  std::size_t admissible = 0;
  for (auto _ : state) {
    admissible = 0;
    MotionCandidate best;
    double best_score = -1e300;  // NOLINT
    const double v0 = 0.3, w0 = 0.1;
    const double vlo = std::max(0.0, v0 - 0.1), vhi = std::min(0.5, v0 + 0.1);
    const double wlo = std::max(-1.5, w0 - 0.3), whi = std::min(1.5, w0 + 0.3);
    MotionCandidate c;
    for (int i = 0; i < w.linear_samples; ++i) {
      c.v = vlo + (vhi - vlo) * i / (w.linear_samples - 1);
      for (int j = 0; j < w.angular_samples; ++j) {
        c.w = wlo + (whi - wlo) * j / (w.angular_samples - 1);
        c.path.clear();
        Pose2D p{0, 0, 0.3};
        bool ok = true;
        for (int k = 0; k < w.horizon_steps && ok; ++k) {
          const double mid = p.theta + 0.5 * c.w * w.step;
          p.x += c.v * w.step * std::cos(mid);
          p.y += c.v * w.step * std::sin(mid);
          p.theta += c.w * w.step;
          c.path.push_back(p);
          ok = region.contains(p.x, p.y) && !hits_2d(obs, 0.25, p.x, p.y);
        }
        if (!ok) continue;
        ++admissible;
        const double sc = toward_goal(c);
        if (sc > best_score) {
          best_score = sc;
          best = c;
        }
      }
    }
    benchmark::DoNotOptimize(best);
  }
  state.counters["admissible"] = static_cast<double>(admissible);
}
BENCHMARK(BM_Exact2dBaseline)->Args({0, 120})->Args({50, 120})->Args({50, 10})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
