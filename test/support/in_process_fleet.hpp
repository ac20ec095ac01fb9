// Robots of one test on an in-process market: each composed robot gets its auction participant,
// and the auctioneer runs real rounds over them (the embedded mode's market). Robots are shut
// down when the fleet goes.
#pragma once

#include <memory>
#include <vector>

#include "allocation/auction.hpp"
#include "test_support.hpp"

namespace comutar::test {

struct InProcessFleet {
  ~InProcessFleet() {
    for (auto& r : robots) {
      if (r) r->shutdown(100.0);
    }
  }
  // Puts a composed robot on the market.
  Robot& add(std::unique_ptr<Robot> r) {
    robots.push_back(std::move(r));
    participants.push_back(std::make_unique<AuctionParticipant>(*robots.back()));
    market.add(participants.back().get());
    return *robots.back();
  }

  Catalog catalog;
  PluginLoader loader{catalog};
  Directory dir;
  std::vector<std::unique_ptr<Robot>> robots;
  std::vector<std::unique_ptr<AuctionParticipant>> participants;
  InProcessMarket market;
  Auctioneer auctioneer{market};
};

}  // namespace comutar::test
