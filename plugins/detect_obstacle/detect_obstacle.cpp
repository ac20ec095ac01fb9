// detect_obstacle (Table II): turns range-data into obstacles (circles in the scan's frame) by
// splitting the scan where consecutive returns jump apart. When it watches a region (a query
// for obstacles there, Fig. 2), the robot must stay within sensor range of that region: that is
// its position constraint.
#include <algorithm>
#include <cmath>

#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

class DetectObstacle final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "detect_obstacle",
        .description = "clusters laser returns into circular obstacles",
        .inputs = {{"scan", "range-data", "laser scan to segment"}},
        .outputs = {{"obstacles", "obstacles", "obstacles in the scan's frame"}},
        .tasks = {},
        .params = {ParamSpec::number("cluster_gap", 0.3, 0.01, 5.0, "m", "largest jump between returns of one obstacle"),
                   ParamSpec::integer("min_points", 2, 1, 1000, "fewest returns that make an obstacle"),
                   ParamSpec::number("min_radius", 0.05, 0.0, 10.0, "m", "smallest reported radius"),
                   ParamSpec::number("max_radius", 0.5, 0.05, 100.0, "m",
                                     "runs of returns (walls) longer than twice this are split into several circles"),
                   ParamSpec::flag("watch_region", false, "keep a region within sensor range"),
                   ParamSpec::number("watch_x0", 0.0, -1e6, 1e6, "m", "watched region, map frame"),
                   ParamSpec::number("watch_x1", 0.0, -1e6, 1e6, "m", "watched region, map frame"),
                   ParamSpec::number("watch_y0", 0.0, -1e6, 1e6, "m", "watched region, map frame"),
                   ParamSpec::number("watch_y1", 0.0, -1e6, 1e6, "m", "watched region, map frame"),
                   ParamSpec::number("sensor_range", 8.0, 0.1, 100.0, "m", "range of the laser feeding it"),
                   ParamSpec::number("cpu", 0.1, 0.0, 8.0, "cores", "processing")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "segmentation"},
                        {ResourceOwner::kSelf, "position", "position",
                         "within sensor range of the watched region, or anywhere"}},
    };
  }

  Status configure(ActionContext& ctx) override {
    const Parameters& p = ctx.params();
    if (p.flag("watch_region") &&
        (p.number("watch_x1") <= p.number("watch_x0") || p.number("watch_y1") <= p.number("watch_y0"))) {
      return Error(ErrorCode::kInvalidArgument, "the watched region must have x1 > x0 and y1 > y0");
    }
    return {};
  }

  Status step(ActionContext& ctx) override {
    auto scan = ctx.input_as<RangeData>("scan");
    if (!scan || scan->stamp <= last_stamp_) return {};
    last_stamp_ = scan->stamp;
    return ctx.output_as("obstacles", segment(*scan, ctx.params()));
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    Region where = Region::everywhere();
    if (p.flag("watch_region")) {
      const double r = p.number("sensor_range");
      where = Region::box(p.number("watch_x0") - r, p.number("watch_x1") + r, p.number("watch_y0") - r,
                          p.number("watch_y1") + r);
    }
    return {ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", p.number("cpu")),
            ConstraintFunction::constant(ResourceRef::self("position"), "position", where)};
  }

  static Obstacles segment(const RangeData& scan, const Parameters& p) {
    Obstacles out;
    out.stamp = scan.stamp;
    out.frame_id = scan.frame_id;
    const double gap = p.number("cluster_gap");
    const double max_span = 2.0 * p.number("max_radius");
    const auto min_points = static_cast<std::size_t>(p.integer("min_points"));
    std::vector<std::pair<double, double>> cluster;
    auto flush = [&] {
      if (cluster.size() >= min_points) {
        double cx = 0;
        double cy = 0;
        for (auto [x, y] : cluster) {
          cx += x;
          cy += y;
        }
        cx /= static_cast<double>(cluster.size());
        cy /= static_cast<double>(cluster.size());
        double r = p.number("min_radius");
        for (auto [x, y] : cluster) r = std::max(r, std::hypot(x - cx, y - cy));
        out.obstacles.push_back({cx, cy, r});
      }
      cluster.clear();
    };
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const float range = scan.ranges[i];
      if (!(range >= scan.range_min && range <= scan.range_max)) {  // no return (also NaN)
        flush();
        continue;
      }
      const double a = scan.origin.theta + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
      const double x = scan.origin.x + range * std::cos(a);
      const double y = scan.origin.y + range * std::sin(a);
      if (!cluster.empty() && (std::hypot(x - cluster.back().first, y - cluster.back().second) > gap ||
                               std::hypot(x - cluster.front().first, y - cluster.front().second) > max_span)) {
        flush();
      }
      cluster.emplace_back(x, y);
    }
    flush();
    return out;
  }

 private:
  double last_stamp_ = -1.0;
};

}  // namespace

COMUTAR_PLUGIN("detect_obstacle", registrar) { registrar.add_action<DetectObstacle>(); }
