#include "feasibility/position_feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fcl/fcl.h>

namespace comutar {

struct PositionFeasibility::Impl {
  double radius;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  mutable fcl::CollisionObjectd footprint;  // inflated by the margin
  mutable fcl::CollisionObjectd bare;       // the robot itself

  Impl(double r, double bare_radius)
      : radius(r),
        footprint(std::make_shared<fcl::Cylinderd>(r, 1.0), fcl::Transform3d::Identity()),
        bare(std::make_shared<fcl::Cylinderd>(bare_radius, 1.0), fcl::Transform3d::Identity()) {}

  static fcl::Transform3d planar(double x, double y, double theta) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = fcl::Vector3d(x, y, 0.0);
    tf.linear() = fcl::AngleAxisd(theta, fcl::Vector3d::UnitZ()).toRotationMatrix();
    return tf;
  }

  bool hits(double x, double y) const {
    // The footprint is a disc: only its translation changes.
    footprint.setTranslation(fcl::Vector3d(x, y, 0.0));
    footprint.computeAABB();
    fcl::DefaultCollisionData<double> data;
    manager.collide(&footprint, &data, fcl::DefaultCollisionFunction<double>);
    return data.result.isCollision();
  }

  // The distance from the footprint at (x, y) to the nearest obstacle (0 when touching; infinity
  // without obstacles), less a millimetre for the distance solver's tolerance.
  double clearance(double x, double y) const { return distance(footprint, x, y); }
  // The same for the robot without the margin: how far inside the margin it is.
  double bare_clearance(double x, double y) const { return distance(bare, x, y); }

  // The bare clearance of a robot at (x, y) inside the margin; nullopt when it is clear of it.
  std::optional<double> wedged(double x, double y, double clear) const {
    if (clear > 0.0 || !hits(x, y)) return std::nullopt;
    return bare_clearance(x, y);
  }
  // Is a pose of the horizon blocked? Inside the margin only when nearer than a wedged robot is.
  bool blocks(double x, double y, const std::optional<double>& wedged_clear) const {
    return hits(x, y) && (!wedged_clear || bare_clearance(x, y) < *wedged_clear - 1e-4);
  }

  double distance(fcl::CollisionObjectd& shape, double x, double y) const {
    if (obstacles.empty()) return std::numeric_limits<double>::infinity();
    shape.setTranslation(fcl::Vector3d(x, y, 0.0));
    shape.computeAABB();
    fcl::DefaultDistanceData<double> data;
    manager.distance(&shape, &data, fcl::DefaultDistanceFunction<double>);
    return std::max(0.0, data.result.min_distance - 1e-3);
  }
};

PositionFeasibility::PositionFeasibility(double footprint_radius, double margin)
    : impl_(std::make_unique<Impl>(footprint_radius + margin, footprint_radius)) {}
PositionFeasibility::~PositionFeasibility() = default;

void PositionFeasibility::set_obstacles(const std::vector<ObstacleShape>& obstacles) {
  impl_->manager.clear();
  impl_->obstacles.clear();
  for (const ObstacleShape& o : obstacles) {
    std::shared_ptr<fcl::CollisionGeometryd> geom;
    if (o.kind == ObstacleShape::Kind::kCircle) {
      geom = std::make_shared<fcl::Cylinderd>(o.radius, 1.0);
    } else {
      geom = std::make_shared<fcl::Boxd>(o.length, o.width, 1.0);
    }
    auto obj = std::make_unique<fcl::CollisionObjectd>(geom, Impl::planar(o.x, o.y, o.theta));
    obj->computeAABB();
    impl_->manager.registerObject(obj.get());
    impl_->obstacles.push_back(std::move(obj));
  }
  impl_->manager.setup();
}

std::size_t PositionFeasibility::obstacle_count() const { return impl_->obstacles.size(); }

bool PositionFeasibility::collides(const Pose2D& pose) const { return impl_->hits(pose.x, pose.y); }

FeasibilityResult PositionFeasibility::evaluate(const Pose2D& pose, double v, double w, const KinematicLimits& limits,
                                                const DynamicWindowOptions& window, const Region& admissible,
                                                const CandidateScore& score, const CandidateFilter& admits) const {
  FeasibilityResult out;
  // The dynamic window: velocities reachable within one control period, within the limits.
  const double v_lo = std::max(limits.allow_reverse ? -limits.max_linear_velocity : 0.0,
                               v - limits.max_linear_acceleration * window.control_period);
  const double v_hi = std::min(limits.max_linear_velocity, v + limits.max_linear_acceleration * window.control_period);
  const double w_lo = std::max(-limits.max_angular_velocity, w - limits.max_angular_acceleration * window.control_period);
  const double w_hi = std::min(limits.max_angular_velocity, w + limits.max_angular_acceleration * window.control_period);
  const int nv = std::max(1, window.linear_samples);
  const int nw = std::max(1, window.angular_samples);
  // Already outside the admissible region (a keep-out disc grew around the robot, or a task
  // whose corridor it is not in yet): a candidate is then admissible if it ends inside or at
  // least nearer to it, so that the robot can get there.
  const bool escaping = !admissible.contains(pose.x, pose.y);
  const double outside_now = escaping ? admissible.outside_by(pose.x, pose.y) : 0.0;
  // Every point nearer to the pose than these is inside the region, and clear of the map: the
  // checks below are skipped for it, with the same outcome (most candidates never get near).
  const double region_clear = escaping ? 0.0 : admissible.clearance(pose.x, pose.y);
  const double map_clear = impl_->clearance(pose.x, pose.y);
  // Already inside the margin of an obstacle (a command that took effect late): a pose of the
  // horizon inside the margin is then blocked only if it is nearer than the robot is now, so
  // that it can drive out rather than stand there with every candidate blocked.
  const std::optional<double> wedged = impl_->wedged(pose.x, pose.y, map_clear);
  const double region_clear2 = region_clear * region_clear, map_clear2 = map_clear * map_clear;
  MotionCandidate c;
  c.path.reserve(static_cast<std::size_t>(window.horizon_steps));
  for (int i = 0; i < nv; ++i) {
    c.v = nv == 1 ? v_lo : v_lo + (v_hi - v_lo) * i / (nv - 1);
    for (int j = 0; j < nw; ++j) {
      c.w = nw == 1 ? w_lo : w_lo + (w_hi - w_lo) * j / (nw - 1);
      ++out.sampled;
      c.path.clear();
      Pose2D p = pose;
      bool ok = true;
      // Midpoint integration with the heading turned by a constant step: rotate the heading's
      // unit vector instead of evaluating sin and cos at every step.
      const double turn = c.w * window.step;
      const double ct = std::cos(turn), st = std::sin(turn);
      double hx = std::cos(pose.theta + 0.5 * turn), hy = std::sin(pose.theta + 0.5 * turn);  // mid-step heading
      for (int k = 0; k < window.horizon_steps && ok; ++k) {
        p.x += c.v * window.step * hx;
        p.y += c.v * window.step * hy;
        p.theta += turn;
        if (p.theta > M_PI) p.theta -= 2 * M_PI;
        if (p.theta <= -M_PI) p.theta += 2 * M_PI;
        const double nx = hx * ct - hy * st;
        hy = hx * st + hy * ct;
        hx = nx;
        c.path.push_back(p);
        // The region first: it is cheap, and a candidate outside it needs no collision check.
        const bool last = k + 1 == window.horizon_steps;
        const double moved2 = (p.x - pose.x) * (p.x - pose.x) + (p.y - pose.y) * (p.y - pose.y);
        if ((!escaping || last) && moved2 >= region_clear2 && !admissible.contains(p.x, p.y) &&
            (!escaping || admissible.outside_by(p.x, p.y) > outside_now - 1e-3)) {
          ++out.outside;
          ok = false;
        } else if (moved2 >= map_clear2 && impl_->blocks(p.x, p.y, wedged)) {
          ++out.blocked;
          ok = false;
        }
      }
      if (!ok) continue;
      if (admits && !admits(c)) {
        ++out.refused;
        continue;
      }
      ++out.admissible;
      const double sc = score ? score(c) : 0.0;
      if (!out.best || sc > out.best_score) {
        out.best = c;
        out.best_score = sc;
      }
    }
  }
  return out;
}

}  // namespace comutar
