#include "comutar/sim/simulator.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "disc_grid.hpp"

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
// `c`, `s`: cos and sin of -o.theta (a scan works them out once per box, not once per beam).
double ray_box(double px, double py, double dx, double dy, const Obstacle& o, double c, double s) {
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

double ray_box(double px, double py, double dx, double dy, const Obstacle& o) {
  return ray_box(px, py, dx, dy, o, std::cos(-o.theta), std::sin(-o.theta));
}

// The radius of the disc around an obstacle's centre that holds it.
double extent_of(const Obstacle& o) {
  return o.shape == Obstacle::Shape::kCircle ? o.radius : 0.5 * std::hypot(o.length, o.width);
}

// Whether a disc of radius r at (x, y) cannot meet a shape within `extent` of (cx, cy): a
// conservative test without square roots or trigonometry (a little margin, so that it never
// skips what the exact test would find).
bool clearly_apart(double x, double y, double r, double cx, double cy, double extent) {
  const double dx = x - cx, dy = y - cy, reach = r + extent;
  return dx * dx + dy * dy > reach * reach * (1 + 1e-9) + 1e-9;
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

struct Simulator::Grid {
  DiscGrid<Body> bodies;
};

void Simulator::file_bodies() {
  if (!grid_) grid_ = std::make_unique<Grid>();
  max_radius_ = 0.0;
  double fastest = 0.0;
  for (const auto& b : bodies_) {
    max_radius_ = std::max(max_radius_, b->spec.radius);
    fastest = std::max(fastest, b->spec.max_linear_velocity);
  }
  // Bodies are filed again once one may have moved kFilingBudget since (step() counts), and a
  // step moves one by at most its top speed, or out of a box's overlap by its radius: queries
  // reach that much further. The grid only prunes, so a generous margin costs a few tests,
  // never a contact.
  reach_margin_ = kFilingBudget + 2.0 * fastest * dt_ + max_radius_ + 1e-3;
  moved_since_filing_ = 0.0;
  const double cell = std::max(2.0, 4.0 * max_radius_);
  grid_->bodies.build(world_.x0, world_.y0, world_.x1, world_.y1, cell, bodies_,
                      [](const Body& b) { return std::make_pair(b.pose.x, b.pose.y); });
}

template <class F>
void Simulator::bodies_near(double x, double y, double reach, F f) const {
  grid_->bodies.near(x, y, reach + max_radius_ + reach_margin_, f);
}

namespace {

// The beams of a scan whose rays may meet a disc of `extent` around (cx, cy), seen from (px, py):
// those within the angle it subtends (a little wider, so that rounding never drops a hit), every
// beam when the disc holds the sensor; at most three runs [first, last] (a scan of nearly a full
// turn sees a shape at both ends). Beam i points at start + i * step.
struct BeamRuns {
  std::array<std::pair<int, int>, 3> runs{};
  int count = 0;
};

BeamRuns beams_toward(double px, double py, double cx, double cy, double extent, double start, double step, int beams) {
  BeamRuns out;
  const double d = std::sqrt((cx - px) * (cx - px) + (cy - py) * (cy - py));
  if (beams <= 1 || step <= 0 || d <= extent * (1 + 1e-9) + 1e-9) {
    out.runs[0] = {0, beams - 1};
    out.count = 1;
    return out;
  }
  const double half = std::asin(std::min(1.0, extent / d)) + 1e-6;
  const double rel = std::remainder(std::atan2(cy - py, cx - px) - start, 2 * M_PI);
  int done_to = -1;  // the shifted windows may overlap when the scan is nearly a full turn
  for (const double r : {rel, rel + 2 * M_PI, rel - 2 * M_PI}) {
    const int first = std::max({0, static_cast<int>(std::ceil((r - half) / step)), done_to + 1});
    const int last = std::min(beams - 1, static_cast<int>(std::floor((r + half) / step)));
    if (first <= last) out.runs[static_cast<std::size_t>(out.count++)] = {first, last};
    done_to = std::max(done_to, last);
  }
  return out;
}

// A shape a scan may see, with the beams toward it.
// Geometry only (no copy of an obstacle's id: no allocation per scan); a box is pointed to, and
// lives through the scan.
struct Candidate {
  double x = 0, y = 0, radius = 0;  // a circle's
  const Obstacle* box = nullptr;    // set: a box instead
  double c = 1.0, s = 0.0;          // cos and sin of -box->theta
  BeamRuns beams;
};


// Each beam's exact direction and distance to the walls, for the beams marked `exact` and those
// whose walls may be within range (found with a rough direction, rotated from the previous
// beam's). The others stay at infinity: no hit.
template <class Walls>
void aim_beams(double theta, double angle_min, double step, double range_max, const Walls& walls, std::vector<char>& exact,
               std::vector<std::pair<double, double>>& dir, std::vector<double>& best) {
  const double c_step = std::cos(step), s_step = std::sin(step);
  double rx = std::cos(theta + angle_min), ry = std::sin(theta + angle_min);
  for (std::size_t k = 0; k < exact.size(); ++k) {
    if (!exact[k]) exact[k] = walls(rx, ry) <= range_max * (1 + 1e-9) + 1e-9;
    if (exact[k]) {
      const double a = theta + angle_min + static_cast<double>(k) * step;  // as a ray cast alone aims it
      const double dx = std::cos(a), dy = std::sin(a);
      dir[k] = {dx, dy};
      best[k] = walls(dx, dy);
    }
    const double nx = rx * c_step - ry * s_step;
    ry = rx * s_step + ry * c_step;
    rx = nx;
  }
}

// Each candidate shape lowers the beams toward it to where they meet it.
void lower_beams(double px, double py, const std::vector<Candidate>& seen, const std::vector<std::pair<double, double>>& dir,
                 std::vector<double>& best) {
  for (const Candidate& c : seen) {
    for (int r = 0; r < c.beams.count; ++r) {
      for (int i = c.beams.runs[static_cast<std::size_t>(r)].first; i <= c.beams.runs[static_cast<std::size_t>(r)].second; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const auto [dx, dy] = dir[k];
        best[k] = std::min(best[k], c.box == nullptr ? ray_circle(px, py, dx, dy, c.x, c.y, c.radius) : ray_box(px, py, dx, dy, *c.box, c.c, c.s));
      }
    }
  }
}

}  // namespace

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
  // Each beam starts at its distance to the walls; each shape within range then lowers the
  // beams it subtends (beams_toward), robots found through the grid: a scan costs the beams plus
  // what is near, not the beams times every shape. A beam that no shape can meet and whose walls
  // are clearly beyond range is no hit: it skips its exact direction (cos and sin of its angle,
  // most of a scan's cost), found roughly by rotating the previous beam's. The rest is worked out
  // exactly as a ray cast alone would be, so scans are the same to the bit.
  const double px = body->pose.x, py = body->pose.y;
  const double start = body->pose.theta + d.angle_min;
  const double step = static_cast<double>(d.angle_increment);
  const auto beams = static_cast<std::size_t>(l.beams);
  // Reused by the scans of this thread: no allocation per scan.
  static thread_local std::vector<double> best;
  static thread_local std::vector<std::pair<double, double>> dir;
  static thread_local std::vector<char> exact;
  static thread_local std::vector<Candidate> seen;
  best.assign(beams, kInf);
  dir.resize(beams);
  exact.assign(beams, 0);
  seen.clear();
  auto consider = [&](const Obstacle& o, double extent) {
    // Beyond range: a shape there could only lower a beam to past range_max, which is no hit.
    if (clearly_apart(px, py, l.range_max, o.x, o.y, extent)) return;
    Candidate c{o.x, o.y, o.radius, nullptr, 1.0, 0.0, beams_toward(px, py, o.x, o.y, extent, start, step, l.beams)};
    if (o.shape != Obstacle::Shape::kCircle) {
      c.box = &o;
      c.c = std::cos(-o.theta);
      c.s = std::sin(-o.theta);
    }
    for (int r = 0; r < c.beams.count; ++r) {
      for (int i = c.beams.runs[static_cast<std::size_t>(r)].first; i <= c.beams.runs[static_cast<std::size_t>(r)].second; ++i) {
        exact[static_cast<std::size_t>(i)] = 1;
      }
    }
    seen.push_back(c);
  };
  for (std::size_t k = 0; k < sim->world_.obstacles.size(); ++k) consider(sim->world_.obstacles[k], sim->extents_[k]);
  for (const BoxState& b : sim->boxes_) consider(b.now, extent_of(b.now));
  sim->bodies_near(px, py, l.range_max, [&](const Body* b) {
    if (b == body) return;
    Obstacle disc;  // a robot's footprint, as the circle it is
    disc.shape = Obstacle::Shape::kCircle;
    disc.x = b->pose.x;
    disc.y = b->pose.y;
    disc.radius = b->spec.radius;
    consider(disc, disc.radius);
  });
  aim_beams(body->pose.theta, d.angle_min, step, l.range_max, [&](double dx, double dy) { return sim->wall_distance(px, py, dx, dy); },
            exact, dir, best);
  lower_beams(px, py, seen, dir, best);
  for (int i = 0; i < l.beams; ++i) {
    const double hit = best[static_cast<std::size_t>(i)];
    if (hit > l.range_max) {
      d.ranges[static_cast<std::size_t>(i)] = std::numeric_limits<float>::infinity();
      continue;
    }
    double r = std::max(hit, 0.0);
    if (l.noise_stddev > 0) r = std::max(l.range_min, r + noise(sim->rng_));
    d.ranges[static_cast<std::size_t>(i)] = static_cast<float>(r);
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
  for (const Obstacle& o : world_.obstacles) extents_.push_back(extent_of(o));
  file_bodies();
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
  for (std::size_t k = 0; k < world_.obstacles.size(); ++k) {
    const Obstacle& o = world_.obstacles[k];
    if (clearly_apart(x, y, r, o.x, o.y, extents_[k])) continue;
    if (o.shape == Obstacle::Shape::kCircle ? std::hypot(x - o.x, y - o.y) < r + o.radius : circle_hits_box(x, y, r, o)) return true;
  }
  bool hit = false;
  bodies_near(x, y, r, [&](const Body* other) {
    hit = hit || (other != &body && !clearly_apart(x, y, r, other->pose.x, other->pose.y, other->spec.radius) &&
                  std::hypot(x - other->pose.x, y - other->pose.y) < r + other->spec.radius);
  });
  return hit;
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
  file_bodies();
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
  double farthest = 0.0;  // this step's longest move
  for (Intent& in : intents) {
    Body* b = in.body;
    const double x0 = b->pose.x, y0 = b->pose.y;
    place(in);
    const double moved = std::copysign(std::hypot(b->pose.x - x0, b->pose.y - y0), b->v >= 0 ? 1.0 : -1.0);
    farthest = std::max(farthest, std::abs(moved));
    b->pose.theta = std::remainder(b->pose.theta + in.turned, 2 * M_PI);
    integrate_odometry(*b, moved, in.turned, unit);
  }
  moved_since_filing_ += farthest;
  if (moved_since_filing_ >= kFilingBudget) file_bodies();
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

// The ray leaves the area through one of the walls.
double Simulator::wall_distance(double x, double y, double dx, double dy) const {
  double best = kInf;
  if (dx > 1e-12) best = std::min(best, (world_.x1 - x) / dx);
  if (dx < -1e-12) best = std::min(best, (world_.x0 - x) / dx);
  if (dy > 1e-12) best = std::min(best, (world_.y1 - y) / dy);
  if (dy < -1e-12) best = std::min(best, (world_.y0 - y) / dy);
  return best;
}

std::optional<double> Simulator::cast_among(double x, double y, double angle, double max_range,
                                            const std::vector<const Obstacle*>& obstacles,
                                            const std::vector<const Body*>& bodies) const {
  const double dx = std::cos(angle);
  const double dy = std::sin(angle);
  double best = wall_distance(x, y, dx, dy);
  for (const Obstacle* o : obstacles) {
    best = std::min(best, o->shape == Obstacle::Shape::kCircle ? ray_circle(x, y, dx, dy, o->x, o->y, o->radius)
                                                               : ray_box(x, y, dx, dy, *o));
  }
  for (const Body* b : bodies) best = std::min(best, ray_circle(x, y, dx, dy, b->pose.x, b->pose.y, b->spec.radius));
  if (best > max_range) return std::nullopt;
  return std::max(best, 0.0);
}

}  // namespace comutar::sim
