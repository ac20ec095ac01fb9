// detect_box (Table II, §IV-B): finds the face of a box of known size in a laser scan and
// reports the box's pose. Returns are split into runs where consecutive points jump apart, and
// runs into straight pieces (split where a point lies farther than `line_tolerance` from the
// chord, as in split-and-merge line extraction). The face is the nearest straight piece ahead
// that is no longer than the face and no shorter than `min_visible`. An end of the piece is a
// corner of the box when the next beam outwards sees past it (no return, or a farther one, or a
// bend); it is occluded when that beam
// hits something nearer (a teammate beside the box). One corner and the face's line fix the box:
// its x axis is the face's normal, pointing away from the scanner, so the box is reported in the
// frame it is pushed in (`length` = depth along x, `width` = the face).
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

struct Point {
  double x, y;
  std::size_t beam;
};

struct Piece {
  std::size_t first, last;  // indices into the point list
};

class DetectBox final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "detect_box",
        .description = "finds a box of known size in a laser scan and reports its pose",
        .inputs = {{"scan", "range-data", "laser scan"}},
        .outputs = {{"box", "box-pose", "the box's pose in the scan's frame"}},
        .tasks = {},
        .params = {ParamSpec::text("box_id", "box", "id the box is reported under"),
                   ParamSpec::number("face_length", 1.2, 0.05, 100.0, "m", "length of the face the robot sees"),
                   ParamSpec::number("depth", 0.6, 0.05, 100.0, "m", "extent of the box behind that face"),
                   ParamSpec::number("max_range", 3.0, 0.1, 100.0, "m", "returns farther than this are ignored"),
                   ParamSpec::number("ahead", 1.2, 0.1, M_PI, "rad", "the face's middle must lie within this bearing"),
                   ParamSpec::number("cluster_gap", 0.2, 0.01, 5.0, "m", "largest jump between returns of one run"),
                   ParamSpec::number("line_tolerance", 0.03, 0.001, 1.0, "m", "largest deviation within one face"),
                   ParamSpec::integer("min_points", 5, 2, 10000, "fewest returns on the face"),
                   ParamSpec::number("min_visible", 0.4, 0.0, 100.0, "m",
                                     "shortest piece of the face taken for it: a round body (a teammate) has "
                                     "straight-looking pieces up to sqrt(8 x radius x line_tolerance) long"),
                   ParamSpec::number("cpu", 0.1, 0.0, 8.0, "cores", "processing")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "line extraction"}},
    };
  }

  Status step(ActionContext& ctx) override {
    auto scan = ctx.input_as<RangeData>("scan");
    if (!scan || scan->stamp <= last_stamp_) return {};
    last_stamp_ = scan->stamp;
    auto box = detect(*scan, ctx.params());
    if (!box) return {};  // nothing box-like in view: no sample rather than a wrong one
    box->box_id = ctx.params().text("box_id");
    return ctx.output_as("box", std::move(*box));
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", ctx.params().number("cpu"))};
  }

  static std::optional<BoxPose> detect(const RangeData& scan, const Parameters& p) {
    const double max_range = p.number("max_range");
    const double tol = p.number("line_tolerance");
    const double face = p.number("face_length");
    auto valid = [&](std::size_t i) {
      const float r = scan.ranges[i];
      return r >= scan.range_min && r <= scan.range_max && r <= max_range;
    };
    auto angle = [&](std::size_t i) {
      return scan.origin.theta + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    };
    std::vector<Point> pts;
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      if (!valid(i)) continue;
      const double a = angle(i);
      pts.push_back({scan.origin.x + scan.ranges[i] * std::cos(a), scan.origin.y + scan.ranges[i] * std::sin(a), i});
    }
    // Runs of consecutive beams whose points stay close, then straight pieces within each run.
    std::vector<Piece> pieces;
    std::size_t start = 0;
    for (std::size_t k = 1; k <= pts.size(); ++k) {
      const bool breaks = k == pts.size() || pts[k].beam != pts[k - 1].beam + 1 ||
                          std::hypot(pts[k].x - pts[k - 1].x, pts[k].y - pts[k - 1].y) > p.number("cluster_gap");
      if (!breaks) continue;
      if (k > start) split(pts, start, k - 1, tol, pieces);
      start = k;
    }
    const auto min_points = static_cast<std::size_t>(p.integer("min_points"));
    std::optional<BoxPose> best;
    double best_distance = 1e300;
    for (const Piece& piece : pieces) {
      if (piece.last - piece.first + 1 < min_points) continue;
      // Least-squares line through the piece: centroid and principal direction.
      double cx = 0, cy = 0;
      const double n = static_cast<double>(piece.last - piece.first + 1);
      for (std::size_t k = piece.first; k <= piece.last; ++k) {
        cx += pts[k].x / n;
        cy += pts[k].y / n;
      }
      double sxx = 0, sxy = 0, syy = 0;
      for (std::size_t k = piece.first; k <= piece.last; ++k) {
        sxx += (pts[k].x - cx) * (pts[k].x - cx);
        sxy += (pts[k].x - cx) * (pts[k].y - cy);
        syy += (pts[k].y - cy) * (pts[k].y - cy);
      }
      const double phi = 0.5 * std::atan2(2 * sxy, sxx - syy);
      const double dx = std::cos(phi), dy = std::sin(phi);
      double s0 = 1e300, s1 = -1e300;
      for (std::size_t k = piece.first; k <= piece.last; ++k) {
        const double s = (pts[k].x - cx) * dx + (pts[k].y - cy) * dy;
        s0 = std::min(s0, s);
        s1 = std::max(s1, s);
      }
      if (s1 - s0 > face + 0.1) continue;  // longer than the face: a wall
      if (s1 - s0 < p.number("min_visible")) continue;  // too short to tell from a round body
      // The normal away from the scanner; the face must be ahead and face us.
      double nx = -dy, ny = dx;
      if ((cx - scan.origin.x) * nx + (cy - scan.origin.y) * ny < 0) {
        nx = -nx;
        ny = -ny;
      }
      const double bearing = std::remainder(std::atan2(cy - scan.origin.y, cx - scan.origin.x) - scan.origin.theta, 2 * M_PI);
      if (std::abs(bearing) > p.number("ahead")) continue;
      const double distance = (cx - scan.origin.x) * nx + (cy - scan.origin.y) * ny;
      if (distance >= best_distance) continue;
      // Which ends are corners? Orient the piece so that the ends follow the beams' order.
      const Point& a = pts[piece.first];
      const Point& b = pts[piece.last];
      const double sa = (a.x - cx) * dx + (a.y - cy) * dy;
      const double sb = (b.x - cx) * dx + (b.y - cy) * dy;
      // A corner estimate along the face, and whether it is clear: the next beam sees far past
      // it (or nothing), rather than something at about the same range that may be beside the
      // box (a teammate touching the face hides its end without being nearer).
      struct Corner {
        double s;
        bool clear;
      };
      auto corner = [&](const Point& end, long outward) -> std::optional<Corner> {
        const long j = static_cast<long>(end.beam) + outward;
        if (j < 0 || j >= static_cast<long>(scan.ranges.size())) return std::nullopt;  // the view ends here
        const double r_end = std::hypot(end.x - scan.origin.x, end.y - scan.origin.y);
        const double s_end = (end.x - cx) * dx + (end.y - cy) * dy;
        const auto jj = static_cast<std::size_t>(j);
        const bool returned = scan.ranges[jj] >= scan.range_min && scan.ranges[jj] <= scan.range_max;
        if (returned && scan.ranges[jj] < r_end - 0.05) return std::nullopt;  // occluded by something nearer
        // The face ends between this beam and the next one: half-way to where the next beam's
        // ray crosses the face's line (or the end itself when it runs parallel).
        const double aj = angle(jj);
        const double ux = std::cos(aj), uy = std::sin(aj);
        const double denom = ux * nx + uy * ny;
        double s_cross = s_end;
        if (std::abs(denom) > 1e-6) {
          const double t = ((cx - scan.origin.x) * nx + (cy - scan.origin.y) * ny) / denom;
          if (t > 0) s_cross = (scan.origin.x + t * ux - cx) * dx + (scan.origin.y + t * uy - cy) * dy;
        }
        const double limit = 0.25 * face;  // never trust a crossing far beyond the end
        s_cross = std::clamp(s_cross, s_end - limit, s_end + limit);
        const bool clear = !returned || scan.ranges[jj] > r_end + 0.3;
        return Corner{0.5 * (s_end + s_cross), clear};
      };
      auto ca = corner(a, -1);
      auto cb = corner(b, +1);
      // Both ends look like corners but the face is shorter than it is: one end is hidden. Keep
      // the clear one; when neither or both are clear, nothing says which end to trust and the
      // piece is not the face.
      if (ca && cb && std::abs(std::abs(cb->s - ca->s) - face) > 0.1) {
        if (ca->clear == cb->clear) continue;
        (ca->clear ? cb : ca).reset();
      }
      double s_mid;
      if (ca && cb) {
        s_mid = 0.5 * (ca->s + cb->s);
      } else if (ca) {
        s_mid = ca->s + (sb > sa ? 0.5 : -0.5) * face;
      } else if (cb) {
        s_mid = cb->s + (sa > sb ? 0.5 : -0.5) * face;
      } else {
        continue;  // no corner in view: the box's place along its face is unknown
      }
      BoxPose out;
      out.stamp = scan.stamp;
      out.frame_id = scan.frame_id;
      const double depth = p.number("depth");
      out.pose.x = cx + s_mid * dx + 0.5 * depth * nx;
      out.pose.y = cy + s_mid * dy + 0.5 * depth * ny;
      out.pose.theta = std::atan2(ny, nx);
      out.length = depth;
      out.width = face;
      best = out;
      best_distance = distance;
    }
    return best;
  }

 private:
  // Splits points [first, last] into straight pieces: recursively at the point farthest from
  // the chord while it lies beyond `tol`.
  static void split(const std::vector<Point>& pts, std::size_t first, std::size_t last, double tol,
                    std::vector<Piece>& out) {
    if (last <= first + 1) {
      out.push_back({first, last});
      return;
    }
    const double ex = pts[last].x - pts[first].x, ey = pts[last].y - pts[first].y;
    const double len = std::hypot(ex, ey);
    std::size_t far = first;
    double far_d = 0.0;
    for (std::size_t k = first + 1; k < last; ++k) {
      const double d = len > 1e-12 ? std::abs((pts[k].x - pts[first].x) * ey - (pts[k].y - pts[first].y) * ex) / len
                                   : std::hypot(pts[k].x - pts[first].x, pts[k].y - pts[first].y);
      if (d > far_d) {
        far_d = d;
        far = k;
      }
    }
    if (far_d <= tol) {
      out.push_back({first, last});
      return;
    }
    // The corner point belongs to both sides' ends; give it to neither (it is a bend).
    if (far > first + 1) split(pts, first, far - 1, tol, out);
    if (far + 1 < last) split(pts, far + 1, last, tol, out);
  }

  double last_stamp_ = -1.0;
};

}  // namespace

COMUTAR_PLUGIN("detect_box", registrar) { registrar.add_action<DetectBox>(); }
