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

#include "allocation/auction.hpp"
#include "auction_instances.hpp"
#include "plugin/plugin_loader.hpp"

namespace {

using namespace comutar;
using namespace comutar::bench;

struct Fleet {
  std::vector<std::unique_ptr<FixedOdometry>> odometry;
  std::vector<std::unique_ptr<Robot>> robots;
  std::vector<std::unique_ptr<AuctionParticipant>> participants;
  InProcessMarket market;
  ~Fleet() {
    for (auto& r : robots) r->shutdown(1e9);
  }
};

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
  std::printf("%8s %12s %12s %12s %12s %14s %12s %13s %13s\n", "robots", "quality", "worst", "p50_us", "p99_us", "tasks_per_s",
              "msgs/auction", "joint_qual", "joint_worst");
  for (std::size_t n : sizes) {
    std::vector<double> ratios, latencies, joint_ratios;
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
      const auto cost = known_costs(robots, producers, consumers);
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
      // The same tasks again, all in one joint round (and the ones left in another).
      for (std::size_t t = 0; t < n; ++t) auctioneer.release("t" + std::to_string(t), 0.2);
      std::vector<TaskSpec> joint;
      for (std::size_t t = 0; t < n; ++t) joint.push_back(transport_task("j" + std::to_string(t), producers[t], consumers[t]));
      auto rounds = auctioneer.run_rounds(joint, 0.3, 10);
      if (!rounds || rounds->allocated() != n) {
        std::fprintf(stderr, "joint: %s\n", rounds ? "not every task was allocated" : rounds.error().message().c_str());
        return 1;
      }
      double joint_total = 0.0;
      for (const AuctionOutcome& o : rounds->tasks) joint_total += o.winner->cost;
      joint_ratios.push_back(joint_total / optimal(cost));
    }
    double mean = 0.0;
    for (double r : ratios) mean += r / static_cast<double>(ratios.size());
    double joint_mean = 0.0;
    for (double r : joint_ratios) joint_mean += r / static_cast<double>(joint_ratios.size());
    std::printf("%8zu %12.3f %12.3f %12.1f %12.1f %14.0f %12.1f %13.3f %13.3f\n", n, mean,
                *std::max_element(ratios.begin(), ratios.end()), percentile(latencies, 0.5), percentile(latencies, 0.99),
                static_cast<double>(auctions) / busy_seconds, messages / static_cast<double>(auctions), joint_mean,
                *std::max_element(joint_ratios.begin(), joint_ratios.end()));
  }
  return 0;
}
