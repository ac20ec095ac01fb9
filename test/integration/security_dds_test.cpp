// DDS Security with real certificates (comutar security init) and real participants: who is
// let in, what access control refuses, and names bound to certificates. The hostile peers are
// data planes of their own, one without credentials and one with a robot's real certificate
// that writes raw framework messages in another's name.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "dataplane/data_plane.hpp"
#include "dataplane/ros2_messages.hpp"
#include "dds/discovery_serializer.hpp"
#include "ros2/ros2_topics.hpp"
#include "security/pki.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class SecurityDdsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain = test::unique_domain(150, 159);
    dir = fs::temp_directory_path() / ("comutar_security_dds_" + std::to_string(::getpid()) + "_" + std::to_string(domain));
    fs::remove_all(dir);
    security::InitOptions o;
    o.dir = dir;
    o.participants = {{"r1", security::Role::kRobot},
                      {"r2", security::Role::kRobot},
                      {"dispatcher", security::Role::kDispatcher},
                      {"watch", security::Role::kMonitor},
                      {"bot", security::Role::kRobot, "/warehouse/bot7"},
                      {"sim", security::Role::kSimulator}};
    ASSERT_TRUE(security::init_security(o).ok());
  }
  void TearDown() override {
    planes.clear();
    fs::remove_all(dir);
  }
  // A participant with `identity`'s certificate ("" : none, security off).
  DataPlane& plane(const std::string& identity, const std::string& name) {
    DataPlaneOptions o;
    o.domain_id = domain;
    o.participant_name = name;
    o.liveliness_lease = 1.0;
    if (!identity.empty()) o.security = (dir / identity).string();
    auto p = DataPlane::create(o, types);
    EXPECT_TRUE(p.ok()) << p.error().message();
    planes.push_back(std::move(*p));
    return *planes.back();
  }
  static void present(DataPlane& p, const std::string& robot) {
    RobotPresence r;
    r.robot_id = robot;
    ASSERT_TRUE(p.announce(r).ok());
  }
  static bool sees(const DataPlane& p, const std::string& robot) {
    for (const auto& r : p.robots()) {
      if (r.robot_id == robot) return true;
    }
    return false;
  }
  // Every auction message `p` receives, by sender.
  struct Heard {
    std::mutex mutex;
    std::vector<AuctionMessage> messages;
    std::size_t from(const std::string& sender) {
      std::lock_guard<std::mutex> lock(mutex);
      return std::count_if(messages.begin(), messages.end(), [&](const AuctionMessage& m) { return sender_of(m) == sender; });
    }
  };
  static void listen(DataPlane& p, Heard& heard) {
    p.on_auction([&heard](const AuctionMessage& m) {
      std::lock_guard<std::mutex> lock(heard.mutex);
      heard.messages.push_back(m);
    });
  }
  static AnnounceMessage announcement(const std::string& auctioneer) {
    AnnounceMessage a;
    a.auctioneer = auctioneer;
    a.auction_id = auctioneer + "/1";
    a.deadline = 1.0;
    a.tasks.push_back({"t1", "quick", "{}"});
    return a;
  }
  static BidsMessage bid(const std::string& bidder) {
    BidsMessage b{"dispatcher", bidder, "dispatcher/1", RoundKind::kSingleTask, {}};
    b.answers.push_back({"t1", BidsMessage::Answer::kBid, "a", 0.0, {bidder + "/a"}, true, ""});
    return b;
  }

  int domain = 0;
  fs::path dir;
  InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  std::vector<std::unique_ptr<DataPlane>> planes;
};

// Authenticated participants find each other; one without credentials sees no robot, hears no
// message and is heard by nobody.
TEST_F(SecurityDdsTest, AnOutsiderWithoutCredentialsDiscoversAndDecodesNothing) {
  DataPlane& r1 = plane("r1", "r1");
  DataPlane& dispatcher = plane("dispatcher", "dispatcher");
  DataPlane& outsider = plane("", "outsider");
  Heard at_r1, at_outsider;
  listen(r1, at_r1);
  listen(outsider, at_outsider);
  present(r1, "r1");
  ASSERT_TRUE(test::wait_until([&] { return sees(dispatcher, "r1"); }, 15s)) << "authenticated peers find each other";
  ASSERT_TRUE(test::wait_until([&] { return dispatcher.auction_readers(AuctionTopic::kAnnounce) >= 2; }, 15s));
  ASSERT_TRUE(dispatcher.send_auction(announcement("dispatcher")).ok());
  ASSERT_TRUE(test::wait_until([&] { return at_r1.from("dispatcher") == 1; }, 10s)) << "r1 hears the dispatcher";
  ASSERT_TRUE(outsider.send_auction(announcement("outsider")).ok());  // written, but no secure reader matches it
  std::this_thread::sleep_for(2s);
  EXPECT_FALSE(sees(outsider, "r1"));
  EXPECT_EQ(at_outsider.from("dispatcher"), 0u) << "the outsider decodes nothing";
  EXPECT_EQ(outsider.auction_readers(AuctionTopic::kAnnounce), 1u) << "its own reader only: no secure reader matched";
  EXPECT_EQ(at_r1.from("outsider"), 0u) << "r1 hears nothing from the outsider";
}

// A revoked certificate (comutar security revoke) is refused at authentication: r2 kept its
// folder from before the revocation (no list, so it starts), but r1 and the dispatcher, given the
// list, never discover it; r1 and the dispatcher still find each other. A monitor whose folder
// predates the list (the control) does authenticate r2: the list is what keeps it out.
TEST_F(SecurityDdsTest, ARevokedIdentityIsNotAuthenticatedByPeersThatHaveTheList) {
  const fs::path stolen = dir.string() + "_r2_before", unaware = dir.string() + "_watch_before";
  for (const auto& [from, to] : {std::pair{dir / "r2", stolen}, std::pair{dir / "watch", unaware}}) {
    fs::remove_all(to);
    fs::copy(from, to, fs::copy_options::recursive);
  }
  auto revoked = security::revoke({dir, {"r2"}, 30});
  ASSERT_TRUE(revoked.ok()) << revoked.error().message();
  DataPlane& r1 = plane("r1", "r1");
  DataPlane& dispatcher = plane("dispatcher", "dispatcher");
  DataPlaneOptions o;
  o.domain_id = domain;
  o.participant_name = "r2";
  o.liveliness_lease = 1.0;
  o.security = stolen.string();
  auto r2 = DataPlane::create(o, types);
  ASSERT_TRUE(r2.ok()) << "its old folder has no list: " << r2.error().message();
  o.participant_name = "watch";
  o.security = unaware.string();
  auto watch = DataPlane::create(o, types);
  ASSERT_TRUE(watch.ok()) << watch.error().message();
  present(r1, "r1");
  present(**r2, "r2");
  ASSERT_TRUE(test::wait_until([&] { return sees(dispatcher, "r1"); }, 15s)) << "r1 and the dispatcher authenticate";
  ASSERT_TRUE(test::wait_until([&] { return sees(**watch, "r2"); }, 15s)) << "without the list, r2 authenticates";
  std::this_thread::sleep_for(2s);
  EXPECT_FALSE(sees(dispatcher, "r2")) << "the dispatcher refused r2's revoked certificate";
  EXPECT_FALSE(sees(r1, "r2"));
  EXPECT_FALSE(sees(**r2, "r1")) << "and r2 heard nothing";
  // r2's folder as it is now (with the list) does not load at all.
  o.security = (dir / "r2").string();
  auto again = DataPlane::create(o, types);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().message().find("revoked"), std::string::npos) << again.error().message();
  r2->reset();
  watch->reset();
  fs::remove_all(stolen);
  fs::remove_all(unaware);
}

// A robot's certificate may not announce: access control refuses the writer, the error says so
// and nobody hears it. Its data goes under its own name only.
TEST_F(SecurityDdsTest, ARobotsIdentityIsRefusedByAccessControlWhenItAnnounces) {
  DataPlane& r1 = plane("r1", "r1");
  DataPlane& watch = plane("watch", "watch");
  Heard at_watch;
  listen(watch, at_watch);
  present(r1, "r1");
  ASSERT_TRUE(test::wait_until([&] { return sees(watch, "r1"); }, 15s));
  const Status s = r1.send_auction(announcement("r1"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("access control refused: participant 'r1' (role robot"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("may not write rt/comutar/auction/announce"), std::string::npos) << s.message();
  auto own = r1.create_writer("rt/r1/localize/pose", "robot-pose", ConnectionQos{});
  EXPECT_TRUE(own.ok()) << own.error().message();
  auto other = r1.create_writer("rt/r2/localize/pose", "robot-pose", ConnectionQos{});
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message().find("access control refused"), std::string::npos) << other.error().message();
  const Status monitor = watch.send_demand(DemandMessage{});
  EXPECT_NE(monitor.message().find("may not write rt/comutar/demands"), std::string::npos) << monitor.message();
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(at_watch.from("r1"), 0u);
}

// A robot whose body is in another ROS 2 namespace (comutar robot --namespace): its identity,
// issued as bot:robot:/warehouse/bot7, lets it drive the body there; r1's does not. The body is
// a simulator's participant, reading cmd_vel as a base driver does.
TEST_F(SecurityDdsTest, ARobotDrivesABodyOnlyInTheNamespaceItsIdentityNames) {
  const std::string cmd_vel = ros2::topic("/warehouse/bot7", "cmd_vel");
  DataPlane& body = plane("sim", "sim");
  std::atomic<int> commands{0};
  ReaderEvents ev;
  ev.on_sample = [&](const Sample& s) { commands += s.get<ros2::Twist>() != nullptr ? 1 : 0; };
  auto reader = body.create_reader(cmd_vel, std::string(InformationTypeOf<ros2::Twist>::name), ros2::command_qos(), ev);
  ASSERT_TRUE(reader.ok()) << reader.error().message();
  DataPlane& bot = plane("bot", "bot");
  auto drive = bot.create_writer(cmd_vel, std::string(InformationTypeOf<ros2::Twist>::name), ros2::command_qos());
  ASSERT_TRUE(drive.ok()) << drive.error().message();
  ASSERT_TRUE(test::wait_until([&] { return (*drive)->matched_readers() == 1; }, 15s)) << "the body's reader admitted the writer";
  ASSERT_TRUE((*drive)->write(Sample::of(ros2::Twist{0.5, 0.1}, 1.0)).ok());
  EXPECT_TRUE(test::wait_until([&] { return commands.load() == 1; }, 10s)) << "the body got the command";
  DataPlane& r1 = plane("r1", "r1");
  auto other = r1.create_writer(cmd_vel, std::string(InformationTypeOf<ros2::Twist>::name), ros2::command_qos());
  ASSERT_FALSE(other.ok()) << "r1's identity does not name that namespace";
  EXPECT_NE(other.error().message().find("access control refused"), std::string::npos) << other.error().message();
}

// r2 holds a real robot certificate and writes raw messages in r1's name: a presence, a bid, a
// demand release. Each is dropped, because r1's name is not r2's certificate's; r2's own bid
// is heard.
TEST_F(SecurityDdsTest, ACertifiedPeerSpeakingInAnothersNameIsDropped) {
  DataPlane& dispatcher = plane("dispatcher", "dispatcher");
  DataPlane& r2 = plane("r2", "r2");
  Heard at_dispatcher;
  listen(dispatcher, at_dispatcher);
  std::atomic<int> demands{0};
  dispatcher.on_demand([&](const DemandMessage&) { ++demands; });
  present(r2, "r2");
  ASSERT_TRUE(test::wait_until([&] { return sees(dispatcher, "r2"); }, 15s));
  DataPlane& forger = plane("r2", "forger");  // another participant with r2's certificate
  present(forger, "r1");
  ASSERT_TRUE(test::wait_until([&] { return r2.auction_readers(AuctionTopic::kBids) >= 2; }, 15s));
  ASSERT_TRUE(r2.send_auction(bid("r1")).ok());
  DemandMessage release;
  release.kind = DemandKind::kRelease;
  release.request_id = "r1/x/1";
  release.sender = "r1";
  release.owner = "r2";
  release.holder = "r1/x";
  ASSERT_TRUE(r2.send_demand(release).ok());
  ASSERT_TRUE(r2.send_auction(bid("r2")).ok());
  ASSERT_TRUE(test::wait_until([&] { return at_dispatcher.from("r2") == 1; }, 10s)) << "r2's own bid is heard";
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(at_dispatcher.from("r1"), 0u) << "the bid in r1's name is dropped";
  EXPECT_FALSE(sees(dispatcher, "r1")) << "so is the presence";
  EXPECT_EQ(demands.load(), 0) << "and the release";
}

// Security off: a participant's presence that changes its robot id to a name another
// participant holds is checked as a new claim (it was taken as an update, past the checks), and
// its old name leaves.
TEST_F(SecurityDdsTest, APresenceRenamedToAnotherRobotsIdIsRefusedAsAConflict) {
  DataPlane& r1 = plane("", "r1");
  DataPlane& other = plane("", "other");
  DataPlane& watch = plane("", "watch");
  present(r1, "r1");
  present(other, "r9");
  ASSERT_TRUE(test::wait_until([&] { return sees(watch, "r1") && sees(watch, "r9"); }, 15s));
  present(other, "r1");
  ASSERT_TRUE(test::wait_until([&] { return !watch.presence_conflicts().empty(); }, 10s)) << "the rename is a conflict";
  EXPECT_EQ(watch.presence_conflicts().front().robot, "r1");
  EXPECT_TRUE(test::wait_until([&] { return !sees(watch, "r9"); }, 5s)) << "the old name left";
  EXPECT_TRUE(sees(watch, "r1"));
  std::size_t r1s = 0;
  for (const auto& r : watch.robots()) r1s += r.robot_id == "r1" ? 1 : 0;
  EXPECT_EQ(r1s, 1u) << "r1 is listed once, its first participant's";
}

// Ten secured participants started one after another in one process, three times over: every
// one authenticates every other and sees its presence. Each participant that comes up discovers
// those already there in a burst, on several sockets at once. Fast DDS 2.9.1 then lost about one
// pair in eight to a data race (dds/discovery_serializer.cpp): two peers discovered at once on two
// threads, and one of them was never authenticated, silently. With
// COMUTAR_FASTDDS_UNSERIALIZED_DISCOVERY=1 (the race back) this test fails in most runs. Three
// unsecured robots share the domain all along: they find each other, and neither side sees the
// other's robots.
TEST_F(SecurityDdsTest, TenSecuredParticipantsStartedTogetherAllAuthenticateEachOther) {
  constexpr int kRobots = 10, kRounds = 3;
  security::InitOptions o;
  o.dir = dir / "fleet";
  for (int i = 0; i < kRobots; ++i) o.participants.push_back({"f" + std::to_string(i), security::Role::kRobot});
  ASSERT_TRUE(security::init_security(o).ok());
  for (int i = 0; i < 3; ++i) present(plane("", "u" + std::to_string(i)), "u" + std::to_string(i));
  std::vector<std::unique_ptr<DataPlane>> unsecured = std::move(planes);
  planes.clear();
  const unsigned long before = dds::serialized_discoveries();
  for (int round = 0; round < kRounds; ++round) {
    planes.clear();
    for (int i = 0; i < kRobots; ++i) present(plane("fleet/f" + std::to_string(i), "f" + std::to_string(i)), "f" + std::to_string(i));
    const auto all_seen = [&] {
      for (const auto& p : planes) {
        for (int i = 0; i < kRobots; ++i) {
          if (!sees(*p, "f" + std::to_string(i))) return false;
        }
      }
      return true;
    };
    if (test::wait_until(all_seen, 40s)) {
      for (const auto& u : unsecured) {
        EXPECT_TRUE(sees(*u, "u0") && sees(*u, "u1") && sees(*u, "u2")) << "the unsecured robots find each other";
        EXPECT_FALSE(sees(*u, "f0")) << "an unsecured participant sees no secured robot";
      }
      EXPECT_FALSE(sees(*planes[0], "u0")) << "a secured participant sees no unsecured robot";
      continue;
    }
    std::string missing;
    for (int a = 0; a < kRobots; ++a) {
      for (int i = 0; i < kRobots; ++i) {
        if (!sees(*planes[a], "f" + std::to_string(i))) missing += " f" + std::to_string(a) + "->f" + std::to_string(i);
      }
    }
    FAIL() << "round " << round + 1 << ": not seen:" << missing;
  }
  EXPECT_GE(dds::serialized_discoveries() - before, static_cast<unsigned long>(kRounds * kRobots * (kRobots - 1)))
      << "libfastrtps calls comutar's discovered_participant(), one per peer discovered";
}

}  // namespace
}  // namespace comutar
