// The standard ROS 2 messages of a robot's devices (dataplane/ros2_messages.hpp) on the wire, as
// rmw_fastrtps and rmw_cyclonedds put them: nav_msgs::msg::dds_::Odometry_, sensor_msgs::...
// LaserScan_, geometry_msgs::...Twist_, nav_msgs::...OccupancyGrid_ (fastddsgen -typeros2 from
// idl/ros2/). Planar: z, roll and pitch are written 0 and ignored when read.
#include "dataplane/ros2_messages.hpp"
#include "dds/ros_time.hpp"
#include "dds/wire_limits.hpp"
#include "dds/type_bindings.hpp"
#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "nav_msgs/msg/OccupancyGridPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "sensor_msgs/msg/LaserScanPubSubTypes.h"

namespace comutar::dds {
namespace {

template <class T, class D, class PubSub>
TypeBinding make(void (*to)(const T&, D&), T (*from)(const D&)) {
  TypeBinding b;
  b.information_type = std::string(InformationTypeOf<T>::name);
  b.device_topic = true;
  b.make_type = [] {
    return static_cast<eprosima::fastdds::dds::TopicDataType*>(new NeverThrows<PubSub>());
  };
  convert_with(b, to, from);
  return b;
}

void set_planar(geometry_msgs::msg::Pose& p, double x, double y, double yaw) {
  p.position().x(x);
  p.position().y(y);
  p.position().z(0.0);
  const ros2::Quaternion q = ros2::quaternion_of(yaw);
  p.orientation().x(q.x);
  p.orientation().y(q.y);
  p.orientation().z(q.z);
  p.orientation().w(q.w);
}

double yaw_of(const geometry_msgs::msg::Quaternion& q) {
  // An all-zero quaternion (a writer that left it unset) is read as no rotation.
  if (q.x() == 0.0 && q.y() == 0.0 && q.z() == 0.0 && q.w() == 0.0) return 0.0;
  return ros2::yaw_of(q.x(), q.y(), q.z(), q.w());
}

void odometry_to(const ros2::Odometry& v, nav_msgs::msg::Odometry& d) {
  d.header().stamp(to_ros_time(v.stamp));
  d.header().frame_id(v.frame_id);
  d.child_frame_id(v.child_frame_id);
  set_planar(d.pose().pose(), v.x, v.y, v.yaw);
  d.pose().covariance(v.pose_covariance);
  d.twist().twist().linear().x(v.linear);
  d.twist().twist().linear().y(0.0);
  d.twist().twist().linear().z(0.0);
  d.twist().twist().angular().x(0.0);
  d.twist().twist().angular().y(0.0);
  d.twist().twist().angular().z(v.angular);
  d.twist().covariance(v.twist_covariance);
}
ros2::Odometry odometry_from(const nav_msgs::msg::Odometry& d) {
  ros2::Odometry v;
  v.stamp = from_ros_time(d.header().stamp());
  v.frame_id = d.header().frame_id();
  v.child_frame_id = d.child_frame_id();
  v.x = d.pose().pose().position().x();
  v.y = d.pose().pose().position().y();
  v.yaw = yaw_of(d.pose().pose().orientation());
  v.pose_covariance = d.pose().covariance();
  v.linear = d.twist().twist().linear().x();
  v.angular = d.twist().twist().angular().z();
  v.twist_covariance = d.twist().covariance();
  return v;
}

void scan_to(const ros2::LaserScan& v, sensor_msgs::msg::LaserScan& d) {
  d.header().stamp(to_ros_time(v.stamp));
  d.header().frame_id(v.frame_id);
  d.angle_min(v.angle_min);
  d.angle_max(v.angle_max);
  d.angle_increment(v.angle_increment);
  d.time_increment(v.time_increment);
  d.scan_time(v.scan_time);
  d.range_min(v.range_min);
  d.range_max(v.range_max);
  d.ranges(v.ranges);
  d.intensities(v.intensities);
}
ros2::LaserScan scan_from(const sensor_msgs::msg::LaserScan& d) {
  ros2::LaserScan v;
  v.stamp = from_ros_time(d.header().stamp());
  v.frame_id = d.header().frame_id();
  v.angle_min = d.angle_min();
  v.angle_max = d.angle_max();
  v.angle_increment = d.angle_increment();
  v.time_increment = d.time_increment();
  v.scan_time = d.scan_time();
  v.range_min = d.range_min();
  v.range_max = d.range_max();
  v.ranges = d.ranges();
  v.intensities = d.intensities();
  return v;
}

void twist_to(const ros2::Twist& v, geometry_msgs::msg::Twist& d) {
  d.linear().x(v.linear);
  d.linear().y(0.0);
  d.linear().z(0.0);
  d.angular().x(0.0);
  d.angular().y(0.0);
  d.angular().z(v.angular);
}
ros2::Twist twist_from(const geometry_msgs::msg::Twist& d) { return {d.linear().x(), d.angular().z()}; }

void grid_to(const ros2::OccupancyGrid& v, nav_msgs::msg::OccupancyGrid& d) {
  d.header().stamp(to_ros_time(v.stamp));
  d.header().frame_id(v.frame_id);
  d.info().map_load_time(to_ros_time(v.stamp));
  d.info().resolution(v.resolution);
  d.info().width(v.width);
  d.info().height(v.height);
  set_planar(d.info().origin(), v.origin_x, v.origin_y, v.origin_yaw);
  d.data(v.data);
}
ros2::OccupancyGrid grid_from(const nav_msgs::msg::OccupancyGrid& d) {
  ros2::OccupancyGrid v;
  v.stamp = from_ros_time(d.header().stamp());
  v.frame_id = d.header().frame_id();
  v.resolution = d.info().resolution();
  v.width = d.info().width();
  v.height = d.info().height();
  v.origin_x = d.info().origin().position().x();
  v.origin_y = d.info().origin().position().y();
  v.origin_yaw = yaw_of(d.info().origin().orientation());
  v.data = d.data();
  return v;
}

}  // namespace

std::vector<TypeBinding> ros2_bindings() {
  return {make<ros2::Odometry, nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>(&odometry_to, &odometry_from),
          make<ros2::LaserScan, sensor_msgs::msg::LaserScan, sensor_msgs::msg::LaserScanPubSubType>(&scan_to, &scan_from),
          make<ros2::Twist, geometry_msgs::msg::Twist, geometry_msgs::msg::TwistPubSubType>(&twist_to, &twist_from),
          make<ros2::OccupancyGrid, nav_msgs::msg::OccupancyGrid, nav_msgs::msg::OccupancyGridPubSubType>(&grid_to,
                                                                                                       &grid_from)};
}

}  // namespace comutar::dds
