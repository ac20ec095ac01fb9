// What both auction benchmarks share: the robots (localize + transport at fixed poses), the
// random single-robot transport tasks and their known costs, the optimal assignment they are
// compared with (Hungarian method), and percentiles.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "comutar/devices.hpp"
#include "robot/robot.hpp"

namespace comutar::bench {

class FixedOdometry final : public OdometrySource {
 public:
  explicit FixedOdometry(Pose2D p) : pose_(p) {}
  std::optional<RobotPose> pose(Time t) override {
    RobotPose r;
    r.stamp = t;
    r.frame_id = "odom";
    r.pose = pose_;
    return r;
  }

 private:
  Pose2D pose_;
};

class NoDirectory final : public ResourceDirectory {
 public:
  ResourceLedger* ledger_of_robot(std::string_view) override { return nullptr; }
  ResourceLedger* environment_ledger() override { return nullptr; }
};

inline const char* kRobot = R"({"id": "%s", "resources": {"cpu": {"capacity": 1}, "bandwidth": {"capacity": 100}, "position": {}},
  "actions": [{"name": "localize", "action": "localize"}, {"name": "transport", "action": "transport"}]})";

// Optimal assignment of n tasks to n robots, minimising Σ cost[r][t] (Hungarian method, O(n³)).
inline double optimal(const std::vector<std::vector<double>>& cost) {
  const std::size_t n = cost.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1), v(n + 1);
  std::vector<std::size_t> p(n + 1), way(n + 1);
  for (std::size_t i = 1; i <= n; ++i) {
    p[0] = i;
    std::size_t j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[j0] = true;
      const std::size_t i0 = p[j0];
      double delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const std::size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  double total = 0.0;
  for (std::size_t j = 1; j <= n; ++j) total += cost[p[j] - 1][j - 1];
  return total;
}

inline double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

inline TaskSpec transport_task(const std::string& id, const Pose2D& producer, const Pose2D& consumer) {
  return {id, "transport",
          Parameters({{"producer_x", producer.x}, {"producer_y", producer.y}, {"consumer_x", consumer.x},
                      {"consumer_y", consumer.y}, {"trips", std::int64_t{1}}, {"corridor", 1000.0}})};
}


// What each robot's transport bids for each task: distance to the producer plus the leg, plus
// localize's 1; the same numbers the auction sees.
inline std::vector<std::vector<double>> known_costs(const std::vector<Pose2D>& robots, const std::vector<Pose2D>& producers,
                                                    const std::vector<Pose2D>& consumers) {
  const std::size_t n = robots.size();
  std::vector<std::vector<double>> cost(n, std::vector<double>(producers.size()));
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t t = 0; t < producers.size(); ++t) {
      const double leg = std::hypot(consumers[t].x - producers[t].x, consumers[t].y - producers[t].y);
      cost[r][t] = std::hypot(robots[r].x - producers[t].x, robots[r].y - producers[t].y) + leg + 1.0;
    }
  }
  return cost;
}

}  // namespace comutar::bench
