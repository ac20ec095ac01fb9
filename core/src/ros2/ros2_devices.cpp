#include "ros2/ros2_devices.hpp"

#include <cmath>
#include <deque>
#include <limits>
#include <mutex>

#include "ros2/ros2_topics.hpp"

namespace comutar::ros2 {

RangeData range_data_of(const LaserScan& scan, const Odometry& odom) {
  RangeData d;
  d.stamp = scan.stamp;
  d.frame_id = odom.frame_id;
  d.origin = {odom.x, odom.y, odom.yaw};
  d.angle_min = scan.angle_min;
  d.angle_increment = scan.angle_increment;
  d.range_min = scan.range_min;
  d.range_max = scan.range_max;
  d.ranges = scan.ranges;
  for (float& r : d.ranges) {
    if (!std::isfinite(r)) r = std::numeric_limits<float>::infinity();  // NaN compares as a return
  }
  return d;
}

RobotPose robot_pose_of(const Odometry& odom, const std::string& robot) {
  RobotPose p;
  p.stamp = odom.stamp;
  p.frame_id = odom.frame_id;
  p.robot_id = robot;
  p.pose = {odom.x, odom.y, odom.yaw};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.covariance[3 * i + j] = odom.pose_covariance[planar_index(i, j)];
  }
  return p;
}

struct Ros2Devices::Impl {
  DeviceOptions options;
  std::string ns;
  std::function<double()> now;
  mutable std::mutex mutex;
  std::deque<Odometry> odoms;  // the newest last, a second's worth: a scan takes the nearest pose
  std::optional<double> odom_heard_at;  // the robot's clock when the newest odometry came
  std::optional<LaserScan> scan;
  std::optional<double> scan_heard_at;
  std::optional<OccupancyGrid> map;
  bool stale = false;  // as last judged by odometry_stale
  std::unique_ptr<SampleReader> odom_reader, scan_reader, map_reader;
  std::unique_ptr<SampleWriter> cmd_writer;

  void send(double linear, double angular) { (void)cmd_writer->write(Sample::of(Twist{linear, angular}, now())); }

  struct Laser final : RangeSensor {
    Impl* impl = nullptr;
    std::optional<RangeData> scan(Time t) override {
      std::lock_guard<std::mutex> lock(impl->mutex);
      if (!impl->scan || impl->odoms.empty() || t - *impl->scan_heard_at > impl->options.scan_stale_after) return std::nullopt;
      const Odometry* nearest = &impl->odoms.back();
      for (const Odometry& o : impl->odoms) {
        if (std::abs(o.stamp - impl->scan->stamp) < std::abs(nearest->stamp - impl->scan->stamp)) nearest = &o;
      }
      return range_data_of(*impl->scan, *nearest);
    }
  } laser;
  struct Odom final : OdometrySource {
    Impl* impl = nullptr;
    std::optional<RobotPose> pose(Time t) override {
      std::lock_guard<std::mutex> lock(impl->mutex);
      if (impl->odoms.empty() || t - *impl->odom_heard_at > impl->options.stale_after) return std::nullopt;
      return robot_pose_of(impl->odoms.back(), impl->options.robot);
    }
  } odometry;
  struct Drive final : VelocityActuator {
    Impl* impl = nullptr;
    void command(double linear, double angular) override {
      bool blind = false;
      {
        std::lock_guard<std::mutex> lock(impl->mutex);
        blind = impl->stale || impl->odoms.empty();
      }
      if (blind) linear = angular = 0.0;  // never drive blind
      impl->send(linear, angular);
    }
  } drive;
};

Result<std::unique_ptr<Ros2Devices>> Ros2Devices::create(DataPlane& plane, const DeviceOptions& options,
                                                         std::function<double()> now) {
  const std::string ns = options.ns.empty() ? options.robot : options.ns;
  COMUTAR_RETURN_IF_ERROR(check_namespace(ns));
  std::unique_ptr<Ros2Devices> d(new Ros2Devices());
  d->impl_ = std::make_unique<Impl>();
  Impl* impl = d->impl_.get();
  impl->options = options;
  impl->ns = normalized_namespace(ns);
  impl->now = std::move(now);
  impl->laser.impl = impl->odometry.impl = impl->drive.impl = impl;
  ReaderEvents odoms;
  odoms.on_sample = [impl](const Sample& s) {
    const auto* o = s.get<Odometry>();
    if (o == nullptr) return;
    const double t = impl->now();
    std::lock_guard<std::mutex> lock(impl->mutex);
    if (!impl->odoms.empty() && o->stamp < impl->odoms.back().stamp) return;  // out of order
    impl->odoms.push_back(*o);
    while (impl->odoms.size() > 1 && impl->odoms.back().stamp - impl->odoms.front().stamp > 1.0) impl->odoms.pop_front();
    impl->odom_heard_at = t;
  };
  COMUTAR_ASSIGN_OR_RETURN(impl->odom_reader, plane.create_reader(topic(impl->ns, "odom"), std::string(InformationTypeOf<Odometry>::name),
                                                                  sensor_qos(), odoms));
  ReaderEvents scans;
  scans.on_sample = [impl](const Sample& s) {
    const auto* l = s.get<LaserScan>();
    if (l == nullptr) return;
    const double t = impl->now();
    std::lock_guard<std::mutex> lock(impl->mutex);
    impl->scan = *l;
    impl->scan_heard_at = t;
  };
  COMUTAR_ASSIGN_OR_RETURN(impl->scan_reader, plane.create_reader(topic(impl->ns, "scan"), std::string(InformationTypeOf<LaserScan>::name),
                                                                  sensor_qos(), scans));
  ReaderEvents maps;
  maps.on_sample = [impl](const Sample& s) {
    if (const auto* g = s.get<OccupancyGrid>()) {
      std::lock_guard<std::mutex> lock(impl->mutex);
      impl->map = *g;
    }
  };
  COMUTAR_ASSIGN_OR_RETURN(impl->map_reader, plane.create_reader(topic("", "map"), std::string(InformationTypeOf<OccupancyGrid>::name),
                                                                 map_qos(), maps));
  COMUTAR_ASSIGN_OR_RETURN(impl->cmd_writer, plane.create_writer(topic(impl->ns, "cmd_vel"), std::string(InformationTypeOf<Twist>::name),
                                                                 command_qos()));
  return d;
}

Ros2Devices::~Ros2Devices() = default;

Devices Ros2Devices::devices() { return Devices{&impl_->laser, &impl_->odometry, &impl_->drive}; }

std::string Ros2Devices::topic_of(const char* device) const { return topic(impl_->ns, device); }

bool Ros2Devices::odometry_heard() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return !impl_->odoms.empty();
}

bool Ros2Devices::scanned() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->scan.has_value();
}

bool Ros2Devices::commands_matched() const { return impl_->cmd_writer->matched_readers() > 0; }

std::optional<OccupancyGrid> Ros2Devices::map() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->map;
}

double Ros2Devices::stale_for(double t) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!impl_->odom_heard_at) return 0.0;
  const double since = t - *impl_->odom_heard_at;
  return since > impl_->options.stale_after ? since : 0.0;
}

bool Ros2Devices::odometry_stale(double t) {
  bool became = false;
  bool stale = false;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    stale = !impl_->odom_heard_at || t - *impl_->odom_heard_at > impl_->options.stale_after;
    became = stale && !impl_->stale;
    impl_->stale = stale;
  }
  if (became) impl_->send(0.0, 0.0);
  return stale;
}

}  // namespace comutar::ros2
