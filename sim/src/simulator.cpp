#include "comutar/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace comutar::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Distance along a ray from (px, py) with direction (dx, dy) to a circle, or infinity.
double ray_circle(double px, double py, double dx, double dy, double cx, double cy, double r) {
  const double fx = px - cx;
  const double fy = py - cy;
  const double b = fx * dx + fy * dy;
  const double c = fx * fx + fy * fy - r * r;
  const double disc = b * b - c;
  if (disc < 0) return kInf;
  const double s = std::sqrt(disc);
  const double t0 = -b - s;
  const double t1 = -b + s;
  if (t0 >= 0) return t0;
  if (t1 >= 0) return 0.0;  // starts inside
  return kInf;
}

// Distance along a ray to an oriented box (slab method in the box's frame), or infinity.
double ray_box(double px, double py, double dx, double dy, const Obstacle& o) {
  const double c = std::cos(-o.theta);
  const double s = std::sin(-o.theta);
  const double lx = c * (px - o.x) - s * (py - o.y);
  const double ly = s * (px - o.x) + c * (py - o.y);
  const double ldx = c * dx - s * dy;
  const double ldy = s * dx + c * dy;
  const double hx = o.length / 2;
  const double hy = o.width / 2;
  double tmin = -kInf;
  double tmax = kInf;
  auto slab = [&](double p, double d, double h) {
    if (std::abs(d) < 1e-12) return std::abs(p) <= h;
    double t1 = (-h - p) / d;
    double t2 = (h - p) / d;
    if (t1 > t2) std::swap(t1, t2);
    tmin = std::max(tmin, t1);
    tmax = std::min(tmax, t2);
    return tmin <= tmax;
  };
  if (!slab(lx, ldx, hx) || !slab(ly, ldy, hy)) return kInf;
  if (tmax < 0) return kInf;
  return std::max(tmin, 0.0);
}

bool circle_hits_box(double x, double y, double r, const Obstacle& o) {
  const double c = std::cos(-o.theta);
  const double s = std::sin(-o.theta);
  const double lx = c * (x - o.x) - s * (y - o.y);
  const double ly = s * (x - o.x) + c * (y - o.y);
  const double qx = std::clamp(lx, -o.length / 2, o.length / 2);
  const double qy = std::clamp(ly, -o.width / 2, o.width / 2);
  return std::hypot(lx - qx, ly - qy) < r;
}

}  // namespace

struct Simulator::Body {
  RobotSpec spec;
  Pose2D pose;
  double v = 0.0, w = 0.0;          // current velocities
  double cmd_v = 0.0, cmd_w = 0.0;  // commanded
  Pose2D odom;                      // dead reckoning; the odometry frame is the world's at the start
  bool laser_halted = false;

  struct Laser final : RangeSensor {
    Simulator* sim = nullptr;
    Body* body = nullptr;
    std::optional<RangeData> scan(Time t) override;
  } laser;
  struct Odometry final : OdometrySource {
    Body* body = nullptr;
    std::optional<RobotPose> pose(Time t) override {
      RobotPose p;
      p.stamp = t;
      p.frame_id = "odom";
      p.robot_id = body->spec.id;
      p.pose = body->odom;
      return p;
    }
  } odometry;
  struct Drive final : VelocityActuator {
    Body* body = nullptr;
    void command(double linear, double angular) override {
      body->cmd_v = linear;
      body->cmd_w = angular;
    }
  } drive;
};

std::optional<RangeData> Simulator::Body::Laser::scan(Time t) {
  if (body->laser_halted) return std::nullopt;
  const LaserSpec& l = body->spec.laser;
  RangeData d;
  d.stamp = t;
  d.frame_id = "odom";
  d.origin = body->odom;  // what the robot believes; ranges are measured from the true pose
  d.angle_min = static_cast<float>(-l.fov / 2);
  d.angle_increment = static_cast<float>(l.beams > 1 ? l.fov / (l.beams - 1) : 0.0);
  d.range_min = static_cast<float>(l.range_min);
  d.range_max = static_cast<float>(l.range_max);
  d.ranges.resize(static_cast<std::size_t>(l.beams));
  std::normal_distribution<double> noise(0.0, l.noise_stddev);
  // Only shapes that come within range can be hit: find them once per scan, not once per beam.
  std::vector<const Obstacle*> near_obstacles;
  for (const Obstacle& o : sim->world_.obstacles) {
    const double extent = o.shape == Obstacle::Shape::kCircle ? o.radius : 0.5 * std::hypot(o.length, o.width);
    if (std::hypot(o.x - body->pose.x, o.y - body->pose.y) - extent <= l.range_max) near_obstacles.push_back(&o);
  }
  std::vector<const Body*> near_bodies;
  for (const auto& b : sim->bodies_) {
    if (b.get() != body && std::hypot(b->pose.x - body->pose.x, b->pose.y - body->pose.y) - b->spec.radius <= l.range_max) {
      near_bodies.push_back(b.get());
    }
  }
  for (int i = 0; i < l.beams; ++i) {
    const double a = body->pose.theta + d.angle_min + i * static_cast<double>(d.angle_increment);
    auto hit = sim->cast_among(body->pose.x, body->pose.y, a, l.range_max, near_obstacles, near_bodies);
    double r = hit ? *hit : kInf;
    if (hit && l.noise_stddev > 0) r = std::max(l.range_min, r + noise(sim->rng_));
    d.ranges[static_cast<std::size_t>(i)] = hit ? static_cast<float>(r) : std::numeric_limits<float>::infinity();
  }
  return d;
}

Simulator::Simulator(WorldSpec world, double time_step, unsigned seed)
    : world_(std::move(world)), dt_(time_step), rng_(seed) {}

Simulator::~Simulator() = default;

Simulator::Body* Simulator::find(const std::string& robot) {
  for (auto& b : bodies_) {
    if (b->spec.id == robot) return b.get();
  }
  return nullptr;
}

const Simulator::Body* Simulator::find(const std::string& robot) const {
  for (const auto& b : bodies_) {
    if (b->spec.id == robot) return b.get();
  }
  return nullptr;
}

bool Simulator::collides(const Body& body, double x, double y) const {
  const double r = body.spec.radius;
  if (x - r < world_.x0 || x + r > world_.x1 || y - r < world_.y0 || y + r > world_.y1) return true;
  for (const Obstacle& o : world_.obstacles) {
    if (o.shape == Obstacle::Shape::kCircle ? std::hypot(x - o.x, y - o.y) < r + o.radius : circle_hits_box(x, y, r, o)) {
      return true;
    }
  }
  for (const auto& other : bodies_) {
    if (other.get() != &body && std::hypot(x - other->pose.x, y - other->pose.y) < r + other->spec.radius) return true;
  }
  return false;
}

Status Simulator::add_robot(const RobotSpec& spec) {
  if (spec.id.empty()) return Error(ErrorCode::kInvalidArgument, "a simulated robot needs an id");
  if (find(spec.id) != nullptr) return Error(ErrorCode::kAlreadyExists, "robot '" + spec.id + "' is already simulated");
  if (!(spec.radius > 0) || !(spec.max_linear_velocity > 0) || !(spec.max_angular_velocity > 0) ||
      !(spec.max_linear_acceleration > 0) || !(spec.max_angular_acceleration > 0)) {
    return Error(ErrorCode::kInvalidArgument, "robot '" + spec.id + "': sizes and limits must be positive");
  }
  if (!std::isfinite(spec.start.x) || !std::isfinite(spec.start.y) || !std::isfinite(spec.start.theta)) {
    return Error(ErrorCode::kInvalidArgument, "robot '" + spec.id + "': start pose is not finite");
  }
  if (spec.laser.beams < 1 || !(spec.laser.range_max > spec.laser.range_min) || spec.laser.noise_stddev < 0) {
    return Error(ErrorCode::kInvalidArgument, "robot '" + spec.id + "': malformed laser");
  }
  auto body = std::make_unique<Body>();
  body->spec = spec;
  body->pose = spec.start;
  body->odom = spec.start;
  body->laser.sim = this;
  body->laser.body = body.get();
  body->odometry.body = body.get();
  body->drive.body = body.get();
  if (collides(*body, spec.start.x, spec.start.y)) {
    return Error(ErrorCode::kInvalidArgument, "robot '" + spec.id + "' starts inside a wall, an obstacle or a robot");
  }
  bodies_.push_back(std::move(body));
  return {};
}

void Simulator::step() {
  std::normal_distribution<double> unit(0.0, 1.0);
  for (auto& b : bodies_) {
    const RobotSpec& s = b->spec;
    auto approach = [&](double current, double target, double vmax, double amax) {
      target = std::clamp(target, -vmax, vmax);
      const double dv = std::clamp(target - current, -amax * dt_, amax * dt_);
      return current + dv;
    };
    b->v = approach(b->v, b->cmd_v, s.max_linear_velocity, s.max_linear_acceleration);
    b->w = approach(b->w, b->cmd_w, s.max_angular_velocity, s.max_angular_acceleration);
    // Midpoint integration of the unicycle.
    const double mid = b->pose.theta + 0.5 * b->w * dt_;
    const double nx = b->pose.x + b->v * dt_ * std::cos(mid);
    const double ny = b->pose.y + b->v * dt_ * std::sin(mid);
    double moved = b->v * dt_;
    if (collides(*b, nx, ny)) {
      b->v = 0.0;  // blocked: it turns in place but does not advance
      moved = 0.0;
    } else {
      b->pose.x = nx;
      b->pose.y = ny;
    }
    const double turned = b->w * dt_;
    b->pose.theta = std::remainder(b->pose.theta + turned, 2 * M_PI);
    // Odometry integrates what the wheels did, with noise proportional to it.
    const double om = moved + (s.odometry_noise > 0 ? s.odometry_noise * std::abs(moved) * unit(rng_) : 0.0);
    const double ot = turned + (s.odometry_noise > 0 ? s.odometry_noise * std::abs(turned) * unit(rng_) : 0.0);
    const double omid = b->odom.theta + 0.5 * ot;
    b->odom.x += om * std::cos(omid);
    b->odom.y += om * std::sin(omid);
    b->odom.theta = std::remainder(b->odom.theta + ot, 2 * M_PI);
  }
  time_ += dt_;
}

std::optional<Pose2D> Simulator::pose(const std::string& robot) const {
  const Body* b = find(robot);
  if (b == nullptr) return std::nullopt;
  return b->pose;
}

Devices Simulator::devices(const std::string& robot) {
  Body* b = find(robot);
  if (b == nullptr) return {};
  return Devices{&b->laser, &b->odometry, &b->drive};
}

void Simulator::halt_laser(const std::string& robot, bool halted) {
  if (Body* b = find(robot)) b->laser_halted = halted;
}

std::optional<double> Simulator::cast(double x, double y, double angle, double max_range, const std::string& ignore) const {
  std::vector<const Obstacle*> obstacles;
  for (const Obstacle& o : world_.obstacles) obstacles.push_back(&o);
  std::vector<const Body*> bodies;
  for (const auto& b : bodies_) {
    if (b->spec.id != ignore) bodies.push_back(b.get());
  }
  return cast_among(x, y, angle, max_range, obstacles, bodies);
}

std::optional<double> Simulator::cast_among(double x, double y, double angle, double max_range,
                                            const std::vector<const Obstacle*>& obstacles,
                                            const std::vector<const Body*>& bodies) const {
  const double dx = std::cos(angle);
  const double dy = std::sin(angle);
  double best = kInf;
  // Walls: the ray leaves the area through one of them.
  if (dx > 1e-12) best = std::min(best, (world_.x1 - x) / dx);
  if (dx < -1e-12) best = std::min(best, (world_.x0 - x) / dx);
  if (dy > 1e-12) best = std::min(best, (world_.y1 - y) / dy);
  if (dy < -1e-12) best = std::min(best, (world_.y0 - y) / dy);
  for (const Obstacle* o : obstacles) {
    best = std::min(best, o->shape == Obstacle::Shape::kCircle ? ray_circle(x, y, dx, dy, o->x, o->y, o->radius)
                                                               : ray_box(x, y, dx, dy, *o));
  }
  for (const Body* b : bodies) best = std::min(best, ray_circle(x, y, dx, dy, b->pose.x, b->pose.y, b->spec.radius));
  if (best > max_range) return std::nullopt;
  return std::max(best, 0.0);
}

}  // namespace comutar::sim
