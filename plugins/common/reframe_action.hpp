// The paper's data-exporter and data-importer (Table II, §IV-B): one action, two directions.
// Export takes data this robot produced in its own odometry frame and publishes the same data in
// the shared map frame; import takes data a teammate exported in the map frame (its input is fed
// from the other robot) and produces it in this robot's odometry frame, as the robot's own
// producer of that type would have, so it can replace a failed one (Fig. 6: import_data stands
// in for the halted detect_box). The frames are related by the robot's pose in the map (its
// robot-pose input) and in odometry (its odometry device) at the same instant. Export costs the
// link: rate × sample size of bandwidth on the exporting robot.
#pragma once

#include <cmath>
#include <string>

#include <comutar/comutar.hpp>

namespace comutar::plugins {

enum class Reframe { kExport, kImport };

template <Reframe kDirection>
class ReframeAction final : public Action {
  static constexpr bool kExport = kDirection == Reframe::kExport;

 public:
  static ActionManifest manifest() {
    ActionManifest m{
        .name = kExport ? "export_data" : "import_data",
        .description = kExport ? "re-expresses this robot's data (odometry frame) in the shared map frame, for teammates"
                               : "re-expresses a teammate's exported data (map frame) in this robot's odometry frame",
        .inputs = {{"data", std::string(kAnyType), kExport ? "this robot's data, in its odometry frame"
                                                           : "a teammate's data, in the map frame"},
                   {"pose", "robot-pose", "this robot's pose in the map"}},
        .outputs = {{"data", std::string(kAnyType), kExport ? "the same data in the map frame"
                                                            : "the same data in this robot's odometry frame"}},
        .tasks = {},
        .params = {ParamSpec::text("type", "box-pose", "information type carried (box-pose, obstacles, robot-pose, range-data)"),
                   ParamSpec::number("rate_hz", 10.0, 0.1, 1000.0, "Hz", "most samples per second passed on"),
                   ParamSpec::number("cpu", 0.02, 0.0, 8.0, "cores", "processing")},
        .constraints = {{ResourceOwner::kSelf, "cpu", "cpu", "re-framing"}},
    };
    if (!kExport) {
      m.params.push_back(ParamSpec::text("from_action", "export_data",
                                         "takes its data only from instances of this action (map-frame data)"));
    }
    if (kExport) {
      m.params.push_back(ParamSpec::flag("remote_only", true, "its output feeds teammates, not actions on this robot"));
      m.params.push_back(ParamSpec::integer("sample_bytes", 96, 1, 1 << 20, "bytes per sample on the wire"));
      m.constraints.push_back({ResourceOwner::kSelf, "bandwidth", "bandwidth", "rate × sample size, to teammates"});
    }
    return m;
  }

  Status configure(ActionContext& ctx) override {
    const std::string& type = ctx.params().text("type");
    for (const char* known : {"box-pose", "obstacles", "robot-pose", "range-data"}) {
      if (type == known) return {};
    }
    return Error(ErrorCode::kInvalidArgument, "cannot re-frame '" + type + "': it carries no pose");
  }

  Status activate(ActionContext& ctx) override {
    if (ctx.devices().odometry == nullptr) {
      return Error(ErrorCode::kFailedPrecondition, "robot " + ctx.robot_id() + " has no odometry to relate its frames");
    }
    return {};
  }

  Status step(ActionContext& ctx) override {
    auto data = ctx.input("data");
    auto pose = ctx.input_as<RobotPose>("pose");
    if (!data || !pose || data->stamp() < last_stamp_ + 1.0 / ctx.params().number("rate_hz") - 1e-9) return {};
    auto odom = ctx.devices().odometry->pose(pose->stamp);
    if (!odom) return {};
    const Pose2D map_odom = map_from_odom(pose->pose, odom->pose);
    auto out = reframe(*data, kExport ? map_odom : inverse(map_odom), kExport ? "map" : "odom");
    if (!out) return Error(ErrorCode::kInvalidArgument, "input carries " + data->type() + ", which has no pose");
    last_stamp_ = data->stamp();
    return ctx.output("data", std::move(*out));
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    std::vector<ConstraintFunction> out{ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", p.number("cpu"))};
    if (kExport) {
      const double mbps = p.number("rate_hz") * static_cast<double>(p.integer("sample_bytes")) * 8.0 / 1e6;
      out.push_back(ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", mbps));
    }
    return out;
  }

 private:
  double last_stamp_ = -1e300;
};

}  // namespace comutar::plugins
