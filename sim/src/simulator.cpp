#include "comutar/sim/simulator.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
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

// The point of an oriented box closest to (x, y), in world coordinates.
std::pair<double, double> closest_on_box(double x, double y, const Obstacle& o) {
  const double c = std::cos(o.theta);
  const double s = std::sin(o.theta);
  const double lx = c * (x - o.x) + s * (y - o.y);
  const double ly = -s * (x - o.x) + c * (y - o.y);
  const double qx = std::clamp(lx, -o.length / 2, o.length / 2);
  const double qy = std::clamp(ly, -o.width / 2, o.width / 2);
  return {o.x + c * qx - s * qy, o.y + s * qx + c * qy};
}

bool circle_hits_box(double x, double y, double r, const Obstacle& o) {
  const auto [qx, qy] = closest_on_box(x, y, o);
  return std::hypot(x - qx, y - qy) < r;
}

bool box_inside(const Obstacle& o, const WorldSpec& w) {
  const double c = std::cos(o.theta), s = std::sin(o.theta);
  for (double sx : {-0.5, 0.5}) {
    for (double sy : {-0.5, 0.5}) {
      const double x = o.x + c * sx * o.length - s * sy * o.width;
      const double y = o.y + s * sx * o.length + c * sy * o.width;
      if (x < w.x0 || x > w.x1 || y < w.y0 || y > w.y1) return false;
    }
  }
  return true;
}

}  // namespace

struct Simulator::BoxState {
  MovableBox spec;
  Obstacle now;
  std::vector<std::string> pushers;  // during the last step
};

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
  for (const BoxState& b : sim->boxes_) {
    const double extent = 0.5 * std::hypot(b.now.length, b.now.width);
    if (std::hypot(b.now.x - body->pose.x, b.now.y - body->pose.y) - extent <= l.range_max) near_obstacles.push_back(&b.now);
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

// What a robot would do this step, before contacts are resolved.
struct Simulator::Intent {
  Body* body = nullptr;
  double nx = 0, ny = 0;    // where it would be
  double ux = 0, uy = 0;    // its velocity
  double turned = 0;
  int box = -1;             // the box it drives into, if any
  bool carried = false;     // that box moved with it
};

Simulator::Simulator(WorldSpec world, double time_step, unsigned seed)
    : world_(std::move(world)), dt_(time_step), rng_(seed) {
  for (const MovableBox& b : world_.boxes) boxes_.push_back({b, b.shape, {}});
}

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
  if (spec.push_force < 0 || !std::isfinite(spec.push_force)) {
    return Error(ErrorCode::kInvalidArgument, "robot '" + spec.id + "': push_force must be finite and not negative");
  }
  if (collides(*body, spec.start.x, spec.start.y) || box_hit(spec.start.x, spec.start.y, spec.radius) >= 0) {
    return Error(ErrorCode::kInvalidArgument,
                 "robot '" + spec.id + "' starts inside a wall, an obstacle, a box or a robot");
  }
  bodies_.push_back(std::move(body));
  return {};
}

int Simulator::box_hit(double x, double y, double r) const {
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    if (circle_hits_box(x, y, r, boxes_[k].now)) return static_cast<int>(k);
  }
  return -1;
}

bool Simulator::box_blocked(std::size_t index, const Obstacle& moved, const std::vector<const Body*>& pushers) const {
  if (!box_inside(moved, world_)) return true;
  for (const Obstacle& o : world_.obstacles) {
    if (overlap(moved, o)) return true;
  }
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    if (k != index && overlap(moved, boxes_[k].now)) return true;
  }
  for (const auto& b : bodies_) {
    if (std::find(pushers.begin(), pushers.end(), b.get()) == pushers.end() &&
        circle_hits_box(b->pose.x, b->pose.y, b->spec.radius, moved)) {
      return true;
    }
  }
  return false;
}

namespace {

// The rigid motion x = (vx, vy, ρω) of least norm with n_i · (v + ω × r_i) = n_i · u_i for every
// contact: x = Aᵀ (A Aᵀ + λI)⁻¹ b, A's rows (n_x, n_y, (r × n) / ρ), ρ the box's radius of
// gyration (so that turning and sliding are weighed in the same unit).
std::array<double, 3> least_norm_motion(const std::vector<std::array<double, 3>>& a, const std::vector<double>& b) {
  const auto m = static_cast<Eigen::Index>(a.size());
  Eigen::MatrixXd rows(m, 3);
  for (Eigen::Index i = 0; i < m; ++i) rows.row(i) << a[i][0], a[i][1], a[i][2];
  const Eigen::VectorXd rhs = Eigen::Map<const Eigen::VectorXd>(b.data(), m);
  const Eigen::MatrixXd gram = rows * rows.transpose() + 1e-6 * Eigen::MatrixXd::Identity(m, m);
  const Eigen::Vector3d x = rows.transpose() * gram.partialPivLu().solve(rhs);
  return {x[0], x[1], x[2]};
}

}  // namespace

void Simulator::push_boxes(std::vector<Intent>& intents) {
  for (std::size_t k = 0; k < boxes_.size(); ++k) push_box(k, intents);
}

void Simulator::push_box(std::size_t k, std::vector<Intent>& intents) {
  BoxState& box = boxes_[k];
  box.pushers.clear();
  // Each pusher: contact normal n (into the box), lever r × n, normal speed n · u, force.
  struct Contact {
    Intent* in;
    double nx, ny, lever, speed, force;
  };
  std::vector<Contact> contacts;
  double fx = 0, fy = 0;
  for (Intent& in : intents) {
    if (in.box != static_cast<int>(k)) continue;
    const Pose2D& p = in.body->pose;
    const auto [qx, qy] = closest_on_box(p.x, p.y, box.now);
    const double d = std::hypot(qx - p.x, qy - p.y);
    if (d < 1e-9) continue;  // its centre is inside: no meaningful normal, it cannot push
    const double nx = (qx - p.x) / d, ny = (qy - p.y) / d;
    const double along = std::cos(p.theta) * nx + std::sin(p.theta) * ny;
    // The box must give way by as much as the footprint would enter it this step.
    const auto [ex, ey] = closest_on_box(in.nx, in.ny, box.now);
    const double depth = in.body->spec.radius - std::hypot(in.nx - ex, in.ny - ey);
    const double speed = depth / dt_;
    if (along <= 0 || depth <= 0 || in.ux * nx + in.uy * ny <= 0) continue;
    const double f = in.body->spec.push_force * along;
    fx += f * nx;
    fy += f * ny;
    contacts.push_back({&in, nx, ny, (qx - box.now.x) * ny - (qy - box.now.y) * nx, speed, f});
  }
  if (contacts.empty() || std::hypot(fx, fy) <= box.spec.resistance()) return;
  const double rho = std::sqrt((box.now.length * box.now.length + box.now.width * box.now.width) / 12.0);
  std::vector<std::array<double, 3>> a(contacts.size());
  std::vector<double> b(contacts.size());
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    a[i] = {contacts[i].nx, contacts[i].ny, contacts[i].lever / rho};
    b[i] = contacts[i].speed;
  }
  const auto [vx, vy, rw] = least_norm_motion(a, b);
  Obstacle moved = box.now;
  moved.x += vx * dt_;
  moved.y += vy * dt_;
  moved.theta = std::remainder(moved.theta + rw / rho * dt_, 2 * M_PI);
  std::vector<const Body*> who;
  for (const Contact& c : contacts) who.push_back(c.in->body);
  if (box_blocked(k, moved, who)) return;
  box.now = moved;
  for (const Contact& c : contacts) {
    c.in->carried = true;
    box.pushers.push_back(c.in->body->spec.id);
  }
}

Simulator::Intent Simulator::intend(Body& b) const {
  const RobotSpec& s = b.spec;
  auto approach = [&](double current, double target, double vmax, double amax) {
    target = std::clamp(target, -vmax, vmax);
    const double dv = std::clamp(target - current, -amax * dt_, amax * dt_);
    return current + dv;
  };
  b.v = approach(b.v, b.cmd_v, s.max_linear_velocity, s.max_linear_acceleration);
  b.w = approach(b.w, b.cmd_w, s.max_angular_velocity, s.max_angular_acceleration);
  // Midpoint integration of the unicycle.
  const double mid = b.pose.theta + 0.5 * b.w * dt_;
  Intent in;
  in.body = &b;
  in.ux = b.v * std::cos(mid);
  in.uy = b.v * std::sin(mid);
  in.nx = b.pose.x + in.ux * dt_;
  in.ny = b.pose.y + in.uy * dt_;
  in.turned = b.w * dt_;
  // Walls, obstacles and robots are checked once, when the move is applied; here only whether it
  // drives into a box (there is nothing to check in a world without boxes).
  if (!boxes_.empty()) in.box = box_hit(in.nx, in.ny, s.radius);
  return in;
}

void Simulator::place(Intent& in) {
  Body* b = in.body;
  const RobotSpec& s = b->spec;
  const double x0 = b->pose.x, y0 = b->pose.y;
  bool placed = false;
  if (in.carried) {
    // Its box moved with it; step out of any overlap the box's motion left along the normal.
    double x = in.nx, y = in.ny;
    const Obstacle& o = boxes_[static_cast<std::size_t>(in.box)].now;
    const auto [qx, qy] = closest_on_box(x, y, o);
    const double d = std::hypot(x - qx, y - qy);
    if (d > 1e-9 && d < s.radius) {
      x = qx + (x - qx) / d * (s.radius + 1e-9);
      y = qy + (y - qy) / d * (s.radius + 1e-9);
    }
    if (!collides(*b, x, y) && box_hit(x, y, s.radius) < 0) {
      b->pose.x = x;
      b->pose.y = y;
      placed = true;
    }
  } else if (!collides(*b, in.nx, in.ny) && box_hit(in.nx, in.ny, s.radius) < 0) {
    b->pose.x = in.nx;
    b->pose.y = in.ny;
    placed = true;
  }
  if (placed) return;
  // Blocked: it advances to the contact (the longest free part of the step) and stalls.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 12; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double x = x0 + mid * (in.nx - x0), y = y0 + mid * (in.ny - y0);
    (collides(*b, x, y) || box_hit(x, y, s.radius) >= 0 ? hi : lo) = mid;
  }
  const double x = x0 + lo * (in.nx - x0), y = y0 + lo * (in.ny - y0);
  if (lo > 0 && !collides(*b, x, y) && box_hit(x, y, s.radius) < 0) {
    b->pose.x = x;
    b->pose.y = y;
  }
  b->v = 0.0;  // the wheels stall; it may still turn in place
}

// Odometry integrates what the wheels did, with noise proportional to it.
void Simulator::integrate_odometry(Body& b, double moved, double turned, std::normal_distribution<double>& unit) {
  const RobotSpec& s = b.spec;
  const double om = moved + (s.odometry_noise > 0 ? s.odometry_noise * std::abs(moved) * unit(rng_) : 0.0);
  const double ot = turned + (s.odometry_noise > 0 ? s.odometry_noise * std::abs(turned) * unit(rng_) : 0.0);
  const double omid = b.odom.theta + 0.5 * ot;
  b.odom.x += om * std::cos(omid);
  b.odom.y += om * std::sin(omid);
  b.odom.theta = std::remainder(b.odom.theta + ot, 2 * M_PI);
}

void Simulator::step() {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Intent> intents;
  intents.reserve(bodies_.size());
  for (auto& b : bodies_) intents.push_back(intend(*b));
  push_boxes(intents);
  for (Intent& in : intents) {
    Body* b = in.body;
    const double x0 = b->pose.x, y0 = b->pose.y;
    place(in);
    const double moved = std::copysign(std::hypot(b->pose.x - x0, b->pose.y - y0), b->v >= 0 ? 1.0 : -1.0);
    b->pose.theta = std::remainder(b->pose.theta + in.turned, 2 * M_PI);
    integrate_odometry(*b, moved, in.turned, unit);
  }
  time_ += dt_;
}

std::optional<Obstacle> Simulator::box(const std::string& id) const {
  for (const BoxState& b : boxes_) {
    if (b.now.id == id) return b.now;
  }
  return std::nullopt;
}

std::vector<Obstacle> Simulator::boxes() const {
  std::vector<Obstacle> out;
  for (const BoxState& b : boxes_) out.push_back(b.now);
  return out;
}

std::vector<std::string> Simulator::pushers(const std::string& id) const {
  for (const BoxState& b : boxes_) {
    if (b.now.id == id) return b.pushers;
  }
  return {};
}

std::optional<Pose2D> Simulator::pose(const std::string& robot) const {
  const Body* b = find(robot);
  if (b == nullptr) return std::nullopt;
  return b->pose;
}

std::optional<std::pair<double, double>> Simulator::velocity(const std::string& robot) const {
  const Body* b = find(robot);
  if (b == nullptr) return std::nullopt;
  return std::make_pair(b->v, b->w);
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
  for (const BoxState& b : boxes_) obstacles.push_back(&b.now);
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
