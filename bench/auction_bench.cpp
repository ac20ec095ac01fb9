// The auction, in process, on real robots and real plugins (localize + transport): random
// instances of single-robot tasks (each robot can carry one transport; its cost is the distance
// to the producer plus the legs), allocated one auction per task as they arrive. Prints:
//   - quality: the auction's total cost against the optimal assignment (Hungarian method)
//     computed in the same run on the same costs;
//   - award latency (announcement to award) p50/p99 and tasks per second, for N robots;
//   - messages per auction.
// Usage: auction_bench [--instances K] [--robots 2,10,50,100] [--seed S]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "auction.hpp"
#include "plugin_loader.hpp"

namespace {

using namespace comutar;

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

struct Fleet {
  std::vector<std::unique_ptr<FixedOdometry>> odometry;
  std::vector<std::unique_ptr<Robot>> robots;
  std::vector<std::unique_ptr<AuctionParticipant>> participants;
  InProcessMarket market;
  ~Fleet() {
    for (auto& r : robots) r->shutdown(1e9);
  }
};

const char* kRobot = R"({"id": "%s", "resources": {"cpu": {"capacity": 1}, "bandwidth": {"capacity": 100}, "position": {}},
  "actions": [{"name": "localize", "action": "localize"}, {"name": "transport", "action": "transport"}]})";

std::unique_ptr<Fleet> fleet(const Catalog& catalog, NoDirectory& dir, const std::vector<Pose2D>& at) {
  auto f = std::make_unique<Fleet>();
  for (std::size_t i = 0; i < at.size(); ++i) {
    char json[512];
    std::snprintf(json, sizeof json, kRobot, ("r" + std::to_string(i)).c_str());
    auto m = parse_robot_manifest(json);
    f->odometry.push_back(std::make_unique<FixedOdometry>(at[i]));
    auto r = Robot::compose(*m.value, catalog, dir, Devices{nullptr, f->odometry.back().get(), nullptr});
    if (!r) {
      std::fprintf(stderr, "cannot compose: %s\n", r.error().message().c_str());
      std::exit(1);
    }
    f->robots.push_back(std::move(*r));
    (void)f->robots.back()->activate("localize", 0.0);
    f->robots.back()->step(0.05);  // a pose estimate, so that bids know where the robot is
    f->participants.push_back(std::make_unique<AuctionParticipant>(*f->robots.back()));
    f->market.add(f->participants.back().get());
  }
  return f;
}

// Optimal assignment of n tasks to n robots, minimising Σ cost[r][t] (Hungarian method, O(n³)).
double optimal(const std::vector<std::vector<double>>& cost) {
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

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

TaskSpec transport_task(const std::string& id, const Pose2D& producer, const Pose2D& consumer) {
  return {id, "transport",
          Parameters({{"producer_x", producer.x}, {"producer_y", producer.y}, {"consumer_x", consumer.x},
                      {"consumer_y", consumer.y}, {"trips", std::int64_t{1}}, {"corridor", 1000.0}})};
}

}  // namespace

int main(int argc, char** argv) {
  int instances = 20;
  unsigned seed = 1;
  std::vector<std::size_t> sizes{2, 10, 50, 100};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--instances")) instances = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--seed")) seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--robots")) {
      sizes.clear();
      std::stringstream ss(argv[i + 1]);
      for (std::string tok; std::getline(ss, tok, ',');) sizes.push_back(static_cast<std::size_t>(std::stoul(tok)));
    }
  }
  Catalog catalog;
  PluginLoader loader(catalog);
  loader.add_search_path(COMUTAR_PLUGIN_DIR);
  for (const char* p : {"comutar_localize", "comutar_transport"}) {
    auto info = loader.load(p);
    if (!info) {
      std::fprintf(stderr, "%s\n", info.error().message().c_str());
      return 1;
    }
  }
  NoDirectory dir;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-20.0, 20.0);
  auto random_pose = [&] { return Pose2D{coord(rng), coord(rng), 0.0}; };

  std::printf("# auction_bench: in process, localize + transport plugins, %d instances per size, seed %u\n", instances, seed);
  std::printf("%8s %12s %12s %12s %12s %14s %12s\n", "robots", "quality", "worst", "p50_us", "p99_us", "tasks_per_s",
              "msgs/auction");
  for (std::size_t n : sizes) {
    std::vector<double> ratios, latencies;
    double messages = 0.0;
    std::size_t auctions = 0;
    double busy_seconds = 0.0;
    for (int k = 0; k < instances; ++k) {
      std::vector<Pose2D> robots(n), producers(n), consumers(n);
      for (auto& p : robots) p = random_pose();
      for (std::size_t t = 0; t < n; ++t) {
        producers[t] = random_pose();
        consumers[t] = random_pose();
      }
      auto f = fleet(catalog, dir, robots);
      Auctioneer auctioneer(f->market);
      // Known costs: what each robot's transport bids for each task (distance to the producer
      // plus the leg, plus localize's 1), the same numbers the auction sees.
      std::vector<std::vector<double>> cost(n, std::vector<double>(n));
      for (std::size_t r = 0; r < n; ++r) {
        for (std::size_t t = 0; t < n; ++t) {
          const double leg = std::hypot(consumers[t].x - producers[t].x, consumers[t].y - producers[t].y);
          cost[r][t] = std::hypot(robots[r].x - producers[t].x, robots[r].y - producers[t].y) + leg + 1.0;
        }
      }
      double total = 0.0;
      for (std::size_t t = 0; t < n; ++t) {
        const auto t0 = std::chrono::steady_clock::now();
        auto out = auctioneer.run(transport_task("t" + std::to_string(t), producers[t], consumers[t]), 0.1);
        const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        if (!out || !out->winner) {
          std::fprintf(stderr, "task %zu was not allocated\n", t);
          return 1;
        }
        latencies.push_back(us);
        busy_seconds += us * 1e-6;
        messages += static_cast<double>(out->messages);
        ++auctions;
        total += out->winner->cost;
      }
      ratios.push_back(total / optimal(cost));
    }
    double mean = 0.0;
    for (double r : ratios) mean += r / static_cast<double>(ratios.size());
    std::printf("%8zu %12.3f %12.3f %12.1f %12.1f %14.0f %12.1f\n", n, mean, *std::max_element(ratios.begin(), ratios.end()),
                percentile(latencies, 0.5), percentile(latencies, 0.99), static_cast<double>(auctions) / busy_seconds,
                messages / static_cast<double>(auctions));
  }
  return 0;
}
