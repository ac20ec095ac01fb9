#include "comutar/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace comutar::sim {
namespace {

using nlohmann::json;

class Checker {
 public:
  explicit Checker(std::vector<WorldIssue>& issues) : issues_(issues) {}
  void error(const std::string& path, const std::string& message) { issues_.push_back({path, message}); }
  void only(const json& j, const std::string& path, std::initializer_list<const char*> keys) {
    for (const auto& [k, v] : j.items()) {
      bool ok = false;
      for (const char* a : keys) ok = ok || k == a;
      if (!ok) error(path + "/" + k, "unknown key");
    }
  }
  // `key`'s string, `otherwise` when it is absent; one that is not a string is an error.
  std::string text(const json& j, const char* key, const std::string& path, std::string otherwise) {
    auto it = j.find(key);
    if (it == j.end()) return otherwise;
    if (!it->is_string()) {
      error(path + "/" + key, "expected a string");
      return otherwise;
    }
    return it->get<std::string>();
  }
  static constexpr double kMaxMagnitude = 1e4;
  std::optional<double> number(const json& j, const char* key, const std::string& path, bool required,
                               bool positive = false) {
    auto it = j.find(key);
    if (it == j.end()) {
      if (required) error(path + "/" + key, "is required");
      return std::nullopt;
    }
    if (!it->is_number()) {
      error(path + "/" + key, "expected a number");
      return std::nullopt;
    }
    const double v = it->get<double>();
    if (!std::isfinite(v)) {
      error(path + "/" + key, "is not finite");
      return std::nullopt;
    }
    if (std::abs(v) > kMaxMagnitude) {  // 10 km, 10 t: a world's coordinates, sizes and masses
      std::ostringstream os;
      os << v << " is out of range (at most " << kMaxMagnitude << " in magnitude)";
      error(path + "/" + key, os.str());
      return std::nullopt;
    }
    if (positive && v <= 0) {
      std::ostringstream os;
      os << v << " must be positive";
      error(path + "/" + key, os.str());
      return std::nullopt;
    }
    return v;
  }

 private:
  std::vector<WorldIssue>& issues_;
};

// The four corners of a box obstacle.
std::vector<std::pair<double, double>> corners(const Obstacle& o) {
  const double c = std::cos(o.theta), s = std::sin(o.theta);
  std::vector<std::pair<double, double>> out;
  for (double sx : {-0.5, 0.5}) {
    for (double sy : {-0.5, 0.5}) {
      const double lx = sx * o.length, ly = sy * o.width;
      out.emplace_back(o.x + c * lx - s * ly, o.y + s * lx + c * ly);
    }
  }
  return out;
}

bool circle_box(const Obstacle& circle, const Obstacle& box) {
  const double c = std::cos(-box.theta), s = std::sin(-box.theta);
  const double lx = c * (circle.x - box.x) - s * (circle.y - box.y);
  const double ly = s * (circle.x - box.x) + c * (circle.y - box.y);
  const double qx = std::clamp(lx, -box.length / 2, box.length / 2);
  const double qy = std::clamp(ly, -box.width / 2, box.width / 2);
  return std::hypot(lx - qx, ly - qy) < circle.radius;
}

bool box_box(const Obstacle& a, const Obstacle& b) {
  const auto ca = corners(a), cb = corners(b);
  // Separating axes: the two edge directions of each box.
  for (double theta : {a.theta, a.theta + M_PI / 2, b.theta, b.theta + M_PI / 2}) {
    const double ax = std::cos(theta), ay = std::sin(theta);
    auto project = [&](const std::vector<std::pair<double, double>>& pts) {
      double lo = 1e300, hi = -1e300;
      for (auto [x, y] : pts) {
        lo = std::min(lo, x * ax + y * ay);
        hi = std::max(hi, x * ax + y * ay);
      }
      return std::make_pair(lo, hi);
    };
    const auto [alo, ahi] = project(ca);
    const auto [blo, bhi] = project(cb);
    if (ahi <= blo || bhi <= alo) return false;
  }
  return true;
}

}  // namespace

bool overlap(const Obstacle& a, const Obstacle& b) {
  using Shape = Obstacle::Shape;
  if (a.shape == Shape::kCircle && b.shape == Shape::kCircle) return std::hypot(a.x - b.x, a.y - b.y) < a.radius + b.radius;
  if (a.shape == Shape::kCircle) return circle_box(a, b);
  if (b.shape == Shape::kCircle) return circle_box(b, a);
  return box_box(a, b);
}

namespace {

void read_header(Checker& c, const json& j, WorldSpec& w) {
  if (auto a = j.find("allow_overlap"); a != j.end()) {
    if (!a->is_boolean()) {
      c.error("/allow_overlap", "expected a boolean");
    } else {
      w.allow_overlap = a->get<bool>();
    }
  }
  if (auto n = j.find("name"); n != j.end() && n->is_string()) w.name = n->get<std::string>();
  auto b = j.find("bounds");
  if (b == j.end()) return;
  if (!b->is_array() || b->size() != 4 || !std::all_of(b->begin(), b->end(), [](const json& v) { return v.is_number(); })) {
    c.error("/bounds", "expected [x0, x1, y0, y1]");
    return;
  }
  w.x0 = (*b)[0].get<double>();
  w.x1 = (*b)[1].get<double>();
  w.y0 = (*b)[2].get<double>();
  w.y1 = (*b)[3].get<double>();
  if (!(w.x1 > w.x0 && w.y1 > w.y0)) c.error("/bounds", "needs x1 > x0 and y1 > y0");
  for (double v : {w.x0, w.x1, w.y0, w.y1}) {
    if (std::abs(v) > Checker::kMaxMagnitude) {
      c.error("/bounds", "a world spans at most 10 km from its origin (10000 m), not " + std::to_string(v) + " m");
      break;
    }
  }
}

// Calls fn(member, path, index) for each member of the array at `key`, an object or an error.
template <class Fn>
void each_object(Checker& c, const json& j, const char* key, Fn&& fn) {
  auto arr = j.find(key);
  if (arr == j.end()) return;
  const std::string path = std::string("/") + key;
  if (!arr->is_array()) {
    c.error(path, "expected an array");
    return;
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string p = path + "/" + std::to_string(i);
    const json& o = (*arr)[i];
    if (!o.is_object()) {
      c.error(p, "expected an object");
      continue;
    }
    fn(o, p, i);
  }
}

void read_obstacle(Checker& c, const json& o, const std::string& p, std::size_t i, WorldSpec& w,
                   std::set<std::string>& ids) {
  Obstacle ob;
  ob.id = c.text(o, "id", p, "obstacle" + std::to_string(i));
  if (!ids.insert(ob.id).second) c.error(p + "/id", "duplicate obstacle id '" + ob.id + "'");
  const std::string shape = c.text(o, "shape", p, "");
  auto x = c.number(o, "x", p, true);
  auto y = c.number(o, "y", p, true);
  if (shape == "circle") {
    c.only(o, p, {"id", "shape", "x", "y", "radius"});
    ob.shape = Obstacle::Shape::kCircle;
    ob.radius = c.number(o, "radius", p, true, true).value_or(0.0);
  } else if (shape == "box") {
    c.only(o, p, {"id", "shape", "x", "y", "length", "width", "theta"});
    ob.shape = Obstacle::Shape::kBox;
    ob.length = c.number(o, "length", p, true, true).value_or(0.0);
    ob.width = c.number(o, "width", p, true, true).value_or(0.0);
    ob.theta = c.number(o, "theta", p, false).value_or(0.0);
  } else {
    c.error(p + "/shape", "expected \"circle\" or \"box\"");
    return;
  }
  if (!x || !y) return;
  ob.x = *x;
  ob.y = *y;
  if (ob.x < w.x0 || ob.x > w.x1 || ob.y < w.y0 || ob.y > w.y1) c.error(p, "lies outside the world's bounds");
  if (!w.allow_overlap) {
    for (const Obstacle& other : w.obstacles) {
      if (overlap(ob, other)) c.error(p, "overlaps obstacle '" + other.id + "' (set \"allow_overlap\": true if intended)");
    }
  }
  w.obstacles.push_back(ob);
}

void read_box(Checker& c, const json& o, const std::string& p, std::size_t i, WorldSpec& w) {
  c.only(o, p, {"id", "x", "y", "theta", "length", "width", "mass", "friction"});
  MovableBox b;
  b.shape.shape = Obstacle::Shape::kBox;
  b.shape.id = c.text(o, "id", p, "box" + std::to_string(i));
  auto x = c.number(o, "x", p, true);
  auto y = c.number(o, "y", p, true);
  b.shape.theta = c.number(o, "theta", p, false).value_or(0.0);
  b.shape.length = c.number(o, "length", p, true, true).value_or(0.0);
  b.shape.width = c.number(o, "width", p, true, true).value_or(0.0);
  b.mass = c.number(o, "mass", p, false, true).value_or(b.mass);
  b.friction = c.number(o, "friction", p, false, true).value_or(b.friction);
  if (!x || !y || b.shape.length <= 0 || b.shape.width <= 0) return;
  b.shape.x = *x;
  b.shape.y = *y;
  if (std::any_of(w.obstacles.begin(), w.obstacles.end(), [&](const Obstacle& ob) { return ob.id == b.shape.id; }) ||
      std::any_of(w.boxes.begin(), w.boxes.end(), [&](const MovableBox& ob) { return ob.shape.id == b.shape.id; })) {
    c.error(p + "/id", "duplicate id '" + b.shape.id + "'");
  }
  bool inside = true;
  for (const auto& [cx, cy] : corners(b.shape)) inside = inside && cx > w.x0 && cx < w.x1 && cy > w.y0 && cy < w.y1;
  if (!inside) c.error(p, "does not lie inside the world's bounds");
  for (const Obstacle& ob : w.obstacles) {
    if (overlap(b.shape, ob)) c.error(p, "overlaps obstacle '" + ob.id + "'");
  }
  for (const MovableBox& ob : w.boxes) {
    if (overlap(b.shape, ob.shape)) c.error(p, "overlaps box '" + ob.shape.id + "'");
  }
  w.boxes.push_back(b);
}

}  // namespace

Result<WorldSpec> parse_world(const std::string& text, std::vector<WorldIssue>* out_issues) {
  std::vector<WorldIssue> issues;
  Checker c(issues);
  WorldSpec w;
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);  // never throws (1e400 included)
  if (j.is_discarded()) issues.push_back({"/", "malformed JSON (or a number that does not fit a double)"});
  if (issues.empty() && !j.is_object()) c.error("/", "expected an object");
  if (issues.empty()) {
    c.only(j, "", {"name", "bounds", "obstacles", "boxes", "allow_overlap"});
    read_header(c, j, w);
    std::set<std::string> ids;
    each_object(c, j, "obstacles", [&](const json& o, const std::string& p, std::size_t i) { read_obstacle(c, o, p, i, w, ids); });
  }
  // Boxes are checked against the obstacles, so only against a valid set of them.
  if (issues.empty()) {
    each_object(c, j, "boxes", [&](const json& o, const std::string& p, std::size_t i) { read_box(c, o, p, i, w); });
  }
  if (out_issues != nullptr) *out_issues = issues;
  if (!issues.empty()) {
    std::string text_out = "world is invalid:";
    for (const auto& issue : issues) text_out += "\n  " + issue.path + ": " + issue.message;
    return Error(ErrorCode::kInvalidArgument, text_out);
  }
  return w;
}

Result<WorldSpec> load_world(const std::filesystem::path& file) {
  constexpr std::uintmax_t kMaxWorldFile = 16u << 20;  // a FIFO would block, /dev/zero never end
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return Error(std::filesystem::exists(file, ec) ? ErrorCode::kInvalidArgument : ErrorCode::kNotFound,
                 std::filesystem::exists(file, ec) ? "world file " + file.string() + " is not a regular file"
                                                   : "cannot open world file " + file.string());
  }
  if (std::filesystem::file_size(file, ec) > kMaxWorldFile) {
    return Error(ErrorCode::kInvalidArgument, "world file " + file.string() + " is larger than 16 MiB");
  }
  std::ifstream in(file);
  if (!in) return Error(ErrorCode::kNotFound, "cannot open world file " + file.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  auto w = parse_world(ss.str());
  if (!w) return Error(w.error().code(), file.string() + ": " + w.error().message());
  return w;
}

}  // namespace comutar::sim
