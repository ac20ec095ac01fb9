// Who may say what with security off (dataplane/provenance.hpp), one rule at a time: each
// forgery that issue #17 found a peer on the domain could make, and the legitimate message
// beside it.
#include "dataplane/provenance.hpp"

#include <gtest/gtest.h>

#include <set>

namespace comutar {
namespace {

using Verdict = Provenance::Verdict;

class ProvenanceTest : public ::testing::Test {
 protected:
  Provenance p;

  void SetUp() override {
    ASSERT_TRUE(p.claim_robot("r1", "r1peer"));
    ASSERT_TRUE(p.claim_robot("r2", "r2peer"));
    AnnounceMessage a{"alpha/1", "alpha", RoundKind::kSingleTask, 0.5, {}, {{"t", "transport", "{}"}}};
    ASSERT_EQ(p.check(AuctionMessage(a), "dispatcher").verdict, Verdict::kAccept);
  }
  static BidsMessage bid(const std::string& bidder, double cost) {
    BidsMessage b{"alpha", bidder, "alpha/1", RoundKind::kSingleTask, {}};
    b.answers.push_back({"t", BidsMessage::Answer::kBid, "p0", cost, {bidder + "/p0"}, true, ""});
    return b;
  }
  static DemandMessage demand(DemandKind kind, const std::string& sender, const std::string& owner,
                              const std::string& holder) {
    DemandMessage d;
    d.kind = kind;
    d.sender = sender;
    d.owner = owner;
    d.holder = holder;
    return d;
  }
};

TEST_F(ProvenanceTest, ARobotsBidCountsOnlyFromTheParticipantThatAnnouncedIt) {
  EXPECT_EQ(p.check(AuctionMessage(bid("r1", 5)), "r1peer").verdict, Verdict::kAccept);
  const auto forged = p.check(AuctionMessage(bid("r1", 0)), "evil");
  EXPECT_EQ(forged.verdict, Verdict::kDrop);
  EXPECT_NE(forged.why.find("claims to be robot r1"), std::string::npos) << forged.why;
}

TEST_F(ProvenanceTest, ABidderWithNoPresenceWaitsForIt) {
  EXPECT_EQ(p.check(AuctionMessage(bid("ghost", 0)), "evil").verdict, Verdict::kDefer);
  ASSERT_TRUE(p.claim_robot("late", "latepeer"));
  EXPECT_EQ(p.check(AuctionMessage(bid("late", 1)), "latepeer").verdict, Verdict::kAccept);
}

TEST_F(ProvenanceTest, ASecondPresenceOfAnIdIsRefusedUntilTheFirstIsGone) {
  EXPECT_FALSE(p.claim_robot("r1", "evil"));
  ASSERT_EQ(p.conflicts().size(), 1u);
  EXPECT_EQ(p.conflicts().front().robot, "r1");
  EXPECT_EQ(p.conflicts().front().holder, "r1peer");
  EXPECT_EQ(p.conflicts().front().refused, "evil");
  EXPECT_TRUE(p.claim_robot("r1", "r1peer")) << "the holder announcing again is no conflict";
  p.release_robot("r1", "r1peer");
  EXPECT_TRUE(p.conflicts().empty());
  EXPECT_TRUE(p.claim_robot("r1", "restarted"));
  EXPECT_EQ(p.check(AuctionMessage(bid("r1", 5)), "r1peer").verdict, Verdict::kDrop) << "the old participant's";
}

// An auctioneer's name is not bound to a participant (a dispatcher restarted on its store speaks
// from a new one), but it may not be a robot's.
TEST_F(ProvenanceTest, AnAuctioneerMayNotSpeakInARobotsName) {
  AnnounceMessage as_robot{"r1/1", "r1", RoundKind::kSingleTask, 0.5, {}, {{"u", "transport", "{}"}}};
  EXPECT_EQ(p.check(AuctionMessage(as_robot), "evil").verdict, Verdict::kDrop) << "a robot's name";
  EXPECT_EQ(p.check(AuctionMessage(as_robot), "r1peer").verdict, Verdict::kAccept) << "a robot auctioning";
  AnnounceMessage again{"alpha/2", "alpha", RoundKind::kSingleTask, 0.5, {}, {{"u", "transport", "{}"}}};
  EXPECT_EQ(p.check(AuctionMessage(again), "restarted").verdict, Verdict::kAccept) << "alpha restarted";
}

TEST_F(ProvenanceTest, AwardsAndAnnouncementsNameAnAuctionOfTheirAuctioneer) {
  AwardMessage empty{"", "alpha", RoundKind::kSingleTask, {{"t", "r1", "p0", 0.0, {"r1/p0"}, true}}, 0.0};
  EXPECT_EQ(p.check(AuctionMessage(empty), "dispatcher").verdict, Verdict::kDrop);
  AwardMessage other = empty;
  other.auction_id = "beta/7";
  EXPECT_EQ(p.check(AuctionMessage(other), "dispatcher").verdict, Verdict::kDrop);
  AwardMessage good = empty;
  good.auction_id = "alpha/1";
  EXPECT_EQ(p.check(AuctionMessage(good), "dispatcher").verdict, Verdict::kAccept);
  AnnounceMessage a{"beta/1", "alpha", RoundKind::kSingleTask, 0.5, {}, {}};
  EXPECT_EQ(p.check(AuctionMessage(a), "dispatcher").verdict, Verdict::kDrop);
}

TEST_F(ProvenanceTest, AWithdrawComesFromAnAuctioneerOrASupervisor) {
  const auto evil = p.check(AuctionMessage(WithdrawMessage{"t", "evil", ""}), "evil");
  EXPECT_EQ(evil.verdict, Verdict::kDrop);
  EXPECT_NE(evil.why.find("neither announced a round nor acknowledged a report"), std::string::npos) << evil.why;
  EXPECT_EQ(p.check(AuctionMessage(WithdrawMessage{"t", "alpha", ""}), "dispatcher").verdict, Verdict::kAccept);
  // A standby that took over acknowledges the holders' reports: then it may withdraw.
  EXPECT_EQ(p.check(AuctionMessage(WithdrawMessage{"t", "beta", "alpha/1"}), "standby").verdict, Verdict::kDrop);
  ProgressAckMessage ack{"r1", "beta", "u", "alpha/2", 3, 2.0};
  EXPECT_EQ(p.check(AuctionMessage(ack), "standby").verdict, Verdict::kAccept);
  EXPECT_EQ(p.check(AuctionMessage(WithdrawMessage{"t", "beta", "alpha/1"}), "standby").verdict, Verdict::kAccept)
      << "a completed task withdrawn by the dispatcher that took over the others";
}

TEST_F(ProvenanceTest, ADemandIsSentByItsHoldersRobotAndARevokeByItsOwner) {
  EXPECT_EQ(p.check(demand(DemandKind::kRelease, "r2", "r1", "r2/relay"), "r2peer").verdict, Verdict::kAccept);
  EXPECT_EQ(p.check(demand(DemandKind::kRelease, "r2", "r1", "r2/relay"), "evil").verdict, Verdict::kDrop)
      << "a release spoofed as r2";
  EXPECT_EQ(p.check(demand(DemandKind::kRelease, "r1", "r1", "r2/relay"), "r1peer").verdict, Verdict::kDrop)
      << "r1 releasing r2's demands";
  EXPECT_EQ(p.check(demand(DemandKind::kRevoke, "r1", "r1", "r2/relay"), "r1peer").verdict, Verdict::kAccept);
  EXPECT_EQ(p.check(demand(DemandKind::kRevoke, "r1", "r1", "r2/relay"), "evil").verdict, Verdict::kDrop)
      << "a revoke spoofed as r1";
  EXPECT_EQ(p.check(demand(DemandKind::kRevoke, "r2", "r1", "r2/relay"), "r2peer").verdict, Verdict::kDrop)
      << "a revoke by someone else than the owner";
  DemandMessage reserve = demand(DemandKind::kReserve, "zz", "r1", "zz/relay");
  EXPECT_EQ(p.check(reserve, "evil").verdict, Verdict::kDefer) << "a robot nobody announced";
  reserve = demand(DemandKind::kReserve, "r2", "r1", "r2/relay");
  reserve.demands.push_back({"r1/localize", "bandwidth", "bandwidth", {}});
  EXPECT_EQ(p.check(reserve, "r2peer").verdict, Verdict::kDrop) << "a value held by another robot's action";
}

}  // namespace
}  // namespace comutar
