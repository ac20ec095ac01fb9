// Writes the seed corpus of fuzz_messages (test/fuzz/corpus/messages): one sample of each
// framework type, information type and ROS 2 device message, its index in fuzz_messages.cpp's table as the first byte, then its CDR payload.
// The suite checks that the committed seeds are what this writes (fuzz_seeds_current), so they
// follow the IDL. Usage: make_seeds <folder>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "comutar/msg/AuctionPubSubTypes.h"
#include "comutar/msg/DispatchPubSubTypes.h"
#include "comutar/msg/BoxPosePubSubTypes.h"
#include "comutar/msg/FrameworkPubSubTypes.h"
#include "comutar/msg/ObstaclesPubSubTypes.h"
#include "comutar/msg/RangeDataPubSubTypes.h"
#include "comutar/msg/RobotPosePubSubTypes.h"
#include "comutar/msg/VelocityCommandPubSubTypes.h"
#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "nav_msgs/msg/OccupancyGridPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "sensor_msgs/msg/LaserScanPubSubTypes.h"

namespace {

namespace msg = comutar::msg;
std::filesystem::path g_dir;

template <class PubSub, class Msg>
bool write(int index, Msg m) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  if (!type.serialize(&m, &payload)) return false;
  std::string name = type.getName();
  name = name.substr(name.rfind("::") + 2);
  name.pop_back();  // the trailing underscore of the wire name
  std::ofstream out(g_dir / (std::to_string(index) + "-" + name), std::ios::binary);
  out.put(static_cast<char>(index));
  out.write(reinterpret_cast<const char*>(payload.data), payload.length);
  return static_cast<bool>(out);
}

msg::Announcement announcement() {
  msg::Announcement m;
  m.auction_id("d/1");
  m.auctioneer("d");
  m.round(msg::RoundKind::JOINT);
  m.deadline(0.3);
  m.excluded({"r9"});
  msg::AnnouncedTask t;
  t.task_id("t1");
  t.task_kind("transport");
  t.params_json(R"({"trips":1})");
  m.tasks({t});
  return m;
}

msg::BidReply bids() {
  msg::BidReply m;
  m.recipient("d");
  m.bidder("r1");
  m.auction_id("d/1");
  msg::TaskAnswer a;
  a.task_id("t1");
  a.instance("transport");
  a.cost(2.5);
  a.members({"r1/localize", "r1/transport"});
  a.held(true);
  m.answers({a});
  return m;
}

msg::Award award() {
  msg::Award m;
  m.auction_id("d/1");
  m.auctioneer("d");
  msg::TaskAward a;
  a.task_id("t1");
  a.bidder("r1");
  a.instance("transport");
  a.members({"r1/transport"});
  m.awards({a});
  m.holder_lease(2.0);
  return m;
}

msg::DemandMessage demand() {
  msg::DemandMessage m;
  m.kind(msg::DemandKind::RESERVE);
  m.request_id("r2/1");
  m.sender("r2");
  m.owner("r1");
  m.holder("r2/relay");
  msg::DemandValue v;
  v.holder("r2/relay");
  v.resource("position");
  v.kind("position");
  v.stay_in({0, 1, 0, 1});
  v.keep_out({0.5, 0.5, 0.1});
  m.demands({v});
  m.refusals({"bandwidth"});
  return m;
}

msg::RobotAnnouncement presence() {
  msg::RobotAnnouncement m;
  m.robot_id("r1");
  msg::ActionInfo a;
  a.instance("transport");
  a.action("transport");
  a.output_types({"robot-pose"});
  a.tasks({"transport"});
  msg::ParamInfo p;
  p.name("trips");
  p.type("integer");
  p.min(1);
  p.max(100);
  a.task_params({p});
  m.actions({a});
  msg::ResourceInfo r;
  r.name("bandwidth");
  r.kind("bandwidth");
  r.capacity(100);
  m.resources({r});
  m.comutar_version("0.1.0");
  return m;
}

msg::TaskStatus status() {
  msg::TaskStatus m;
  m.task_id("t1");
  m.task_kind("transport");
  m.params_json("{}");
  m.state(msg::TaskState::RUNNING);
  m.coalition({"r1/transport"});
  msg::TaskStep s;
  s.t(1.0);
  s.what("allocated");
  s.state(msg::TaskState::RUNNING);
  m.history({s});
  return m;
}

msg::RobotState robot_state() {
  msg::RobotState m;
  m.robot_id("r1");
  msg::ActionStateInfo a;
  a.instance("transport");
  a.state("active");
  msg::InputLink link;
  link.port("pose");
  link.source("r1/localize/pose");
  a.inputs({link});
  m.actions({a});
  msg::ResourceState r;
  r.name("bandwidth");
  r.kind("bandwidth");
  r.capacity(100);
  r.travels(true);
  msg::DemandValue load;
  load.resource("bandwidth");
  load.scalar(true);
  load.amount(30);
  r.load(load);
  load.holder("r2/relay");
  r.holds({load});
  m.resources({r});
  m.sampled(225);
  m.admissible(200);
  m.footprint_radius(0.2);
  return m;
}

// fuzz_messages' kBound, from index 19 on.
bool write_bound() {
  msg::RobotPose pose;
  pose.robot_id("r1");
  pose.frame_id("map");
  msg::RangeData scan;
  scan.frame_id("r1/laser");
  scan.ranges({1.0f, 2.5f, 8.0f});
  msg::BoxPose box;
  msg::Obstacles obstacles;
  msg::Circle c;
  c.radius(0.3);
  obstacles.obstacles({c});
  msg::VelocityCommand cmd;
  nav_msgs::msg::Odometry odom;
  odom.header().frame_id("odom");
  odom.child_frame_id("base_link");
  sensor_msgs::msg::LaserScan laser;
  laser.ranges({1.0f, 2.0f});
  laser.intensities({0.5f, 0.5f});
  geometry_msgs::msg::Twist twist;
  nav_msgs::msg::OccupancyGrid grid;
  grid.info().width(2);
  grid.info().height(2);
  grid.data({0, 100, -1, 0});
  return write<msg::RobotPosePubSubType>(19, pose) && write<msg::RangeDataPubSubType>(20, scan) &&
         write<msg::BoxPosePubSubType>(21, box) && write<msg::ObstaclesPubSubType>(22, obstacles) &&
         write<msg::VelocityCommandPubSubType>(23, cmd) && write<nav_msgs::msg::OdometryPubSubType>(24, odom) &&
         write<sensor_msgs::msg::LaserScanPubSubType>(25, laser) && write<geometry_msgs::msg::TwistPubSubType>(26, twist) &&
         write<nav_msgs::msg::OccupancyGridPubSubType>(27, grid);
}

bool write_all() {
  msg::StartReport started;
  started.recipient("d");
  started.robot("r1");
  msg::TaskStart ts;
  ts.task_id("t1");
  ts.failed({"localize: no pose"});
  started.tasks({ts});
  msg::Withdrawal withdraw;
  withdraw.task_id("t1");
  withdraw.auctioneer("d");
  msg::ProducerRequest request;
  request.request_id("r1/q1");
  request.type_name("robot-pose");
  msg::OfferReply offer;
  offer.recipient("r1");
  offer.producer("r2");
  offer.members({"r2/localize"});
  msg::OfferRelease release;
  release.recipient("r2");
  release.requester("r1");
  msg::ProgressReport progress;
  progress.robot("r1");
  progress.task_id("t1");
  progress.active({"transport"});
  progress.failed({"survey: stalled"});
  msg::ProgressAck ack;
  ack.recipient("r1");
  ack.auctioneer("d");
  msg::QueryRequest query;
  query.query_id("r1/1");
  query.query("OBSTACLES,ANY,[0:-1s],ANY,15Hz,1cm,20s");
  msg::QueryAnswer answer;
  answer.query_id("r1/1");
  answer.topic("rt/r2/detect/obstacles");
  msg::TaskRequest task;
  task.request_id("ops/1");
  task.op(msg::TaskOp::SUBMIT);
  task.task_kind("transport");
  task.params_json(R"({"trips":2})");
  msg::TaskReply reply;
  reply.recipient("ops");
  reply.error("/params/trips: must be at least 1");
  msg::DispatcherBeat beat;
  beat.dispatcher("d");
  beat.active(true);
  return write<msg::AnnouncementPubSubType>(0, announcement()) && write<msg::BidReplyPubSubType>(1, bids()) &&
         write<msg::AwardPubSubType>(2, award()) && write<msg::StartReportPubSubType>(3, started) &&
         write<msg::WithdrawalPubSubType>(4, withdraw) && write<msg::ProducerRequestPubSubType>(5, request) &&
         write<msg::OfferReplyPubSubType>(6, offer) && write<msg::OfferReleasePubSubType>(7, release) &&
         write<msg::ProgressReportPubSubType>(8, progress) && write<msg::ProgressAckPubSubType>(9, ack) &&
         write<msg::QueryRequestPubSubType>(10, query) && write<msg::QueryAnswerPubSubType>(11, answer) &&
         write<msg::DemandMessagePubSubType>(12, demand()) && write<msg::RobotAnnouncementPubSubType>(13, presence()) &&
         write<msg::TaskRequestPubSubType>(14, task) && write<msg::TaskReplyPubSubType>(15, reply) &&
         write<msg::TaskStatusPubSubType>(16, status()) && write<msg::DispatcherBeatPubSubType>(17, beat) &&
         write<msg::RobotStatePubSubType>(18, robot_state()) && write_bound();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds <folder>\n";
    return 2;
  }
  g_dir = argv[1];
  std::filesystem::create_directories(g_dir);
  if (!write_all()) {
    std::cerr << "error: cannot write the seeds into " << g_dir << "\n";
    return 1;
  }
  return 0;
}
