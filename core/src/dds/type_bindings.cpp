#include "dds/type_bindings.hpp"

#include <cmath>
#include <map>

#include <fastrtps/types/TypeObjectFactory.h>

#include "comutar/msg/BoxPosePubSubTypes.h"
#include "comutar/msg/BoxPoseTypeObject.h"
#include "comutar/msg/VelocityCommandPubSubTypes.h"
#include "comutar/msg/VelocityCommandTypeObject.h"
#include "comutar/msg/RangeDataTypeObject.h"
#include "comutar/msg/RobotPoseTypeObject.h"
#include "comutar/msg/ObstaclesPubSubTypes.h"
#include "comutar/msg/RangeDataPubSubTypes.h"
#include "comutar/msg/RobotPosePubSubTypes.h"
#include "comutar/types.hpp"
#include "dds/ros_time.hpp"
#include "dds/wire_limits.hpp"

namespace comutar::dds {
namespace {

using GetIdentifier = const eprosima::fastrtps::types::TypeIdentifier* (*)(bool);
using GetObject = const eprosima::fastrtps::types::TypeObject* (*)(bool);

// Builds a binding from two conversion functions between C++ struct T and DDS struct D.
// fastddsgen registers the TypeObject under the IDL name (comutar::msg::RobotPose) while
// -typeros2 names the type comutar::msg::dds_::RobotPose_; content filters look the TypeObject
// up by the latter, so it is registered under that name too.
template <class T, class D, class PubSub>
TypeBinding make(void (*to)(const T&, D&), T (*from)(const D&), GetIdentifier id, GetObject object) {
  TypeBinding b;
  b.information_type = std::string(InformationTypeOf<T>::name);
  b.make_type = [id, object] {
    auto* t = new NeverThrows<PubSub>();
    auto* factory = eprosima::fastrtps::types::TypeObjectFactory::get_instance();
    for (bool complete : {true, false}) {
      if (id == nullptr) break;  // no TypeObject: the type has no fields a content filter uses
      if (factory->get_type_object(t->getName(), complete) == nullptr) {
        factory->add_type_object(t->getName(), id(complete), object(complete));
      }
    }
    return static_cast<eprosima::fastdds::dds::TopicDataType*>(t);
  };
  convert_with(b, to, from);
  return b;
}

void pose_to(const RobotPose& v, msg::RobotPose& d) {
  d.stamp(to_ros_time(v.stamp));
  d.frame_id(v.frame_id);
  d.robot_id(v.robot_id);
  d.x(v.pose.x);
  d.y(v.pose.y);
  d.theta(v.pose.theta);
  for (std::size_t i = 0; i < 9; ++i) d.covariance()[i] = v.covariance[i];
}
RobotPose pose_from(const msg::RobotPose& d) {
  RobotPose v;
  v.stamp = from_ros_time(d.stamp());
  v.frame_id = d.frame_id();
  v.robot_id = d.robot_id();
  v.pose = {d.x(), d.y(), d.theta()};
  for (std::size_t i = 0; i < 9; ++i) v.covariance[i] = d.covariance()[i];
  return v;
}

void range_to(const RangeData& v, msg::RangeData& d) {
  d.stamp(to_ros_time(v.stamp));
  d.frame_id(v.frame_id);
  d.origin_x(v.origin.x);
  d.origin_y(v.origin.y);
  d.origin_theta(v.origin.theta);
  d.angle_min(v.angle_min);
  d.angle_increment(v.angle_increment);
  d.range_min(v.range_min);
  d.range_max(v.range_max);
  d.ranges(v.ranges);
}
RangeData range_from(const msg::RangeData& d) {
  RangeData v;
  v.stamp = from_ros_time(d.stamp());
  v.frame_id = d.frame_id();
  v.origin = {d.origin_x(), d.origin_y(), d.origin_theta()};
  v.angle_min = d.angle_min();
  v.angle_increment = d.angle_increment();
  v.range_min = d.range_min();
  v.range_max = d.range_max();
  v.ranges = d.ranges();
  return v;
}

void box_to(const BoxPose& v, msg::BoxPose& d) {
  d.stamp(to_ros_time(v.stamp));
  d.frame_id(v.frame_id);
  d.box_id(v.box_id);
  d.x(v.pose.x);
  d.y(v.pose.y);
  d.theta(v.pose.theta);
  d.length(v.length);
  d.width(v.width);
}
BoxPose box_from(const msg::BoxPose& d) {
  BoxPose v;
  v.stamp = from_ros_time(d.stamp());
  v.frame_id = d.frame_id();
  v.box_id = d.box_id();
  v.pose = {d.x(), d.y(), d.theta()};
  v.length = d.length();
  v.width = d.width();
  return v;
}

void obstacles_to(const Obstacles& v, msg::Obstacles& d) {
  d.stamp(to_ros_time(v.stamp));
  d.frame_id(v.frame_id);
  d.obstacles().clear();
  for (const Circle& c : v.obstacles) {
    msg::Circle m;
    m.x(c.x);
    m.y(c.y);
    m.radius(c.radius);
    d.obstacles().push_back(m);
  }
}
Obstacles obstacles_from(const msg::Obstacles& d) {
  Obstacles v;
  v.stamp = from_ros_time(d.stamp());
  v.frame_id = d.frame_id();
  for (const msg::Circle& c : d.obstacles()) v.obstacles.push_back({c.x(), c.y(), c.radius()});
  return v;
}

void command_to(const VelocityCommand& v, msg::VelocityCommand& d) {
  d.stamp(to_ros_time(v.stamp));
  d.robot_id(v.robot_id);
  d.linear(v.linear);
  d.angular(v.angular);
}
VelocityCommand command_from(const msg::VelocityCommand& d) {
  return {from_ros_time(d.stamp()), d.robot_id(), d.linear(), d.angular()};
}

const std::map<std::string, TypeBinding, std::less<>>& bindings() {
  static const std::map<std::string, TypeBinding, std::less<>> all = [] {
    std::map<std::string, TypeBinding, std::less<>> m;
    for (TypeBinding b : {make<RobotPose, msg::RobotPose, msg::RobotPosePubSubType>(
                              &pose_to, &pose_from, &msg::GetRobotPoseIdentifier, &msg::GetRobotPoseObject),
                          make<RangeData, msg::RangeData, msg::RangeDataPubSubType>(
                              &range_to, &range_from, &msg::GetRangeDataIdentifier, &msg::GetRangeDataObject),
                          make<BoxPose, msg::BoxPose, msg::BoxPosePubSubType>(
                              &box_to, &box_from, &msg::GetBoxPoseIdentifier, &msg::GetBoxPoseObject),
                          make<Obstacles, msg::Obstacles, msg::ObstaclesPubSubType>(
                              // Building the TypeObject of sequence<Circle> crashes in Fast DDS
                              // 2.9.1's TypeObjectFactory; filters never look at obstacles.
                              &obstacles_to, &obstacles_from, nullptr, nullptr),
                          make<VelocityCommand, msg::VelocityCommand, msg::VelocityCommandPubSubType>(
                              &command_to, &command_from, &msg::GetVelocityCommandIdentifier,
                              &msg::GetVelocityCommandObject)}) {
      std::string key = b.information_type;
      m.emplace(std::move(key), std::move(b));
    }
    for (TypeBinding& b : ros2_bindings()) {
      std::string key = b.information_type;
      m.emplace(std::move(key), std::move(b));
    }
    return m;
  }();
  return all;
}

}  // namespace

const TypeBinding* find_binding(std::string_view information_type) {
  auto it = bindings().find(information_type);
  return it == bindings().end() ? nullptr : &it->second;
}

}  // namespace comutar::dds
