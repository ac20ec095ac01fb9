#include "simhost/bridge_devices.hpp"

#include <mutex>

namespace comutar::simhost {

std::string sim_topic(const std::string& robot, const char* what) { return "rt/sim/" + robot + "/" + what; }

ConnectionQos sim_sensor_qos() {
  ConnectionQos q;
  q.reliability = Reliability::kBestEffort;  // the newest sample matters, not every one
  q.history_depth = 1;
  return q;
}

ConnectionQos sim_command_qos() {
  ConnectionQos q;  // reliable, depth 1: the last command always arrives
  return q;
}

struct BridgeDevices::Impl {
  std::string robot;
  mutable std::mutex mutex;
  std::optional<RangeData> scan;
  std::optional<RobotPose> odom;
  std::unique_ptr<SampleReader> scan_reader, odom_reader;
  std::unique_ptr<SampleWriter> cmd_writer;

  struct Laser final : RangeSensor {
    Impl* impl = nullptr;
    std::optional<RangeData> scan(Time t) override {
      std::lock_guard<std::mutex> lock(impl->mutex);
      if (!impl->scan || t - impl->scan->stamp > 0.5) return std::nullopt;  // silent: halted or gone
      return impl->scan;
    }
  } laser;
  struct Odometry final : OdometrySource {
    Impl* impl = nullptr;
    std::optional<RobotPose> pose(Time /*t*/) override {
      std::lock_guard<std::mutex> lock(impl->mutex);
      return impl->odom;
    }
  } odometry;
  struct Drive final : VelocityActuator {
    Impl* impl = nullptr;
    void command(double linear, double angular) override {
      VelocityCommand c;
      {
        std::lock_guard<std::mutex> lock(impl->mutex);
        c.stamp = impl->odom ? impl->odom->stamp : 0.0;
      }
      c.robot_id = impl->robot;
      c.linear = linear;
      c.angular = angular;
      (void)impl->cmd_writer->write(Sample::of(c, c.stamp));
    }
  } drive;
};

Result<std::unique_ptr<BridgeDevices>> BridgeDevices::create(DataPlane& plane, const std::string& robot,
                                                             std::shared_ptr<std::atomic<double>> clock) {
  std::unique_ptr<BridgeDevices> b(new BridgeDevices());
  b->impl_ = std::make_unique<Impl>();
  Impl* impl = b->impl_.get();
  impl->robot = robot;
  impl->laser.impl = impl->odometry.impl = impl->drive.impl = impl;
  ReaderEvents scans;
  scans.on_sample = [impl](const Sample& s) {
    if (const auto* d = s.get<RangeData>()) {
      std::lock_guard<std::mutex> lock(impl->mutex);
      impl->scan = *d;
    }
  };
  COMUTAR_ASSIGN_OR_RETURN(impl->scan_reader, plane.create_reader(sim_topic(robot, "scan"), "range-data", sim_sensor_qos(), scans));
  ReaderEvents odoms;
  odoms.on_sample = [impl, clock](const Sample& s) {
    if (const auto* p = s.get<RobotPose>()) {
      std::lock_guard<std::mutex> lock(impl->mutex);
      if (impl->odom && p->stamp < impl->odom->stamp) return;
      impl->odom = *p;
      if (clock) clock->store(p->stamp);
    }
  };
  COMUTAR_ASSIGN_OR_RETURN(impl->odom_reader, plane.create_reader(sim_topic(robot, "odom"), "robot-pose", sim_sensor_qos(), odoms));
  COMUTAR_ASSIGN_OR_RETURN(impl->cmd_writer, plane.create_writer(sim_topic(robot, "cmd_vel"), "velocity-command", sim_command_qos()));
  return b;
}

BridgeDevices::~BridgeDevices() = default;

Devices BridgeDevices::devices() { return Devices{&impl_->laser, &impl_->odometry, &impl_->drive}; }

std::optional<double> BridgeDevices::clock() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!impl_->odom) return std::nullopt;
  return impl_->odom->stamp;
}

bool BridgeDevices::scanned() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->scan.has_value();
}

bool BridgeDevices::commands_matched() const { return impl_->cmd_writer->matched_readers() > 0; }

}  // namespace comutar::simhost
