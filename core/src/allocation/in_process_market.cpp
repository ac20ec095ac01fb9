#include "allocation/auction.hpp"

#include <algorithm>

namespace comutar {

namespace {

// An input fed in process from another robot's output, for as long as that robot is on the market.
class MarketFeed final : public InputFeed {
 public:
  MarketFeed(InProcessMarket& market, ProducerOffer producer) : market_(market), producer_(std::move(producer)) {}
  std::optional<Sample> latest() const override {
    AuctionParticipant* p = market_.find(producer_.robot);
    if (p == nullptr) return std::nullopt;  // the producer's robot has left
    return p->latest(producer_.instance, producer_.port);
  }
  std::string describe() const override { return producer_.robot + "/" + producer_.instance + "/" + producer_.port; }

 private:
  InProcessMarket& market_;
  ProducerOffer producer_;
};

}  // namespace

void InProcessMarket::remove(const std::string& robot) {
  participants_.erase(std::remove_if(participants_.begin(), participants_.end(),
                                     [&](AuctionParticipant* p) { return p->id() == robot; }),
                      participants_.end());
}

AuctionParticipant* InProcessMarket::find(const std::string& robot) {
  for (AuctionParticipant* p : participants_) {
    if (p->id() == robot) return p;
  }
  return nullptr;
}

std::shared_ptr<InputFeed> InProcessMarket::feed(const ProducerOffer& producer) {
  return std::make_shared<MarketFeed>(*this, producer);
}

std::vector<ProducerOffer> InProcessMarket::request_offers(const OfferRequest& r, Time t) {
  std::vector<ProducerOffer> out;
  for (AuctionParticipant* p : participants_) {
    if (p->id() == r.asker) continue;
    messages_ += 2;  // the request and its answer
    if (auto o = p->offer(r.type, r.from_action, r.task_id, *this, t, r.depth, r.round)) out.push_back(*o);
  }
  return out;
}

void InProcessMarket::release_offer(const std::string& task_id, const ProducerOffer& o, Time t) {
  if (AuctionParticipant* p = find(o.robot)) p->release_task(task_id + "#" + o.instance, t);
}

std::vector<BidAnswer> InProcessMarket::collect_bids(const TaskSpec& task, Time t, const std::set<std::string>& excluded) {
  std::vector<BidAnswer> out;
  messages_ += participants_.size();  // the announcement reaches every robot
  for (AuctionParticipant* p : participants_) {
    if (excluded.count(p->id()) != 0) continue;
    BidAnswer a{p->id(), std::nullopt, {}};
    set_answer(a, p->bid(task, *this, t, 0));
    ++messages_;  // a bid or a refusal
    out.push_back(std::move(a));
  }
  return out;
}

std::vector<std::string> InProcessMarket::award(const std::string& task_id, const std::optional<Bid>& winner, Time t) {
  std::vector<std::string> failed;
  messages_ += participants_.size();  // the award reaches every robot
  for (AuctionParticipant* p : participants_) {
    auto f = p->settle(task_id, winner, t);
    failed.insert(failed.end(), f.begin(), f.end());
  }
  if (winner) {  // a member on a robot no longer on the market did not start
    for (const std::string& m : winner->coalition) {
      if (find(robot_of(m)) == nullptr) failed.push_back(m);
    }
  }
  return failed;
}

void InProcessMarket::release_task(const std::string& task_id, Time t, const std::string& round) {
  for (AuctionParticipant* p : participants_) p->release_task(task_id, t, round);
}

Market::RoundAnswers InProcessMarket::collect_round(const std::vector<TaskSpec>& tasks, Time t,
                                                   const std::set<std::string>& excluded) {
  RoundAnswers out;
  out.round = "round/" + std::to_string(++rounds_);
  out.tasks.resize(tasks.size());
  messages_ += participants_.size();  // one announcement of every task reaches every robot
  for (AuctionParticipant* p : participants_) {
    if (excluded.count(p->id()) != 0) continue;
    auto answers = p->bid_round(tasks, *this, t, out.round);
    ++messages_;  // one answer for every task
    for (std::size_t k = 0; k < tasks.size(); ++k) out.tasks[k].push_back(std::move(answers[k]));
  }
  return out;
}

std::map<std::string, std::vector<std::string>> InProcessMarket::award_round(const std::string& round,
                                                                             const Awards& awards, Time t) {
  std::map<std::string, std::vector<std::string>> failed;
  messages_ += participants_.size();  // one award of every task reaches every robot
  for (AuctionParticipant* p : participants_) {
    for (auto& [task, f] : p->settle_round(awards, t, round)) failed[task].insert(failed[task].end(), f.begin(), f.end());
  }
  for (const auto& [task, winner] : awards) {
    if (!winner) continue;
    for (const std::string& m : winner->coalition) {
      if (find(robot_of(m)) == nullptr) failed[task].push_back(m);
    }
  }
  return failed;
}

std::size_t InProcessMarket::take_message_count(const std::string&) { return std::exchange(messages_, 0); }

}  // namespace comutar
