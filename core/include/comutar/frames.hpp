// Planar frames: composing and inverting SE(2) transforms, and re-expressing the framework's
// spatial information types in another frame (the paper's export/import data, Table II).
#pragma once

#include <cmath>
#include <optional>
#include <string>

#include "comutar/information_type.hpp"
#include "comutar/types.hpp"

namespace comutar {

// a ∘ b: b expressed in a's parent frame (b given in frame a).
inline Pose2D compose(const Pose2D& a, const Pose2D& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, std::remainder(a.theta + b.theta, 2 * M_PI)};
}

inline Pose2D inverse(const Pose2D& a) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, std::remainder(-a.theta, 2 * M_PI)};
}

// The odometry frame's pose in the map, from the robot's pose in both at the same instant.
inline Pose2D map_from_odom(const Pose2D& in_map, const Pose2D& in_odom) { return compose(in_map, inverse(in_odom)); }

// The sample with every pose in it mapped through `to_from` (the pose of its frame in the new
// frame) and its frame_id set to `frame`. nullopt for a type without a pose in it.
inline std::optional<Sample> reframe(const Sample& sample, const Pose2D& to_from, const std::string& frame) {
  if (const BoxPose* b = sample.get<BoxPose>()) {
    BoxPose out = *b;
    out.pose = compose(to_from, b->pose);
    out.frame_id = frame;
    return Sample::of(std::move(out), sample.stamp());
  }
  if (const RobotPose* r = sample.get<RobotPose>()) {
    RobotPose out = *r;
    out.pose = compose(to_from, r->pose);
    out.frame_id = frame;
    return Sample::of(std::move(out), sample.stamp());  // the covariance keeps its frame: rotation-invariant only
  }
  if (const Obstacles* o = sample.get<Obstacles>()) {
    Obstacles out = *o;
    for (Circle& c : out.obstacles) {
      const Pose2D p = compose(to_from, {c.x, c.y, 0.0});
      c.x = p.x;
      c.y = p.y;
    }
    out.frame_id = frame;
    return Sample::of(std::move(out), sample.stamp());
  }
  if (const RangeData* d = sample.get<RangeData>()) {
    RangeData out = *d;
    out.origin = compose(to_from, d->origin);
    out.frame_id = frame;
    return Sample::of(std::move(out), sample.stamp());
  }
  return std::nullopt;
}

}  // namespace comutar
