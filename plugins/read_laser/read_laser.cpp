// read_laser (Table II): produces range-data from the robot's laser range finder.
// φ_comm is what it streams: rate × beams × layers × bits per return; it also draws CPU and power.
#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

class ReadLaser final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "read_laser",
        .description = "reads the laser range finder and publishes its scans",
        .inputs = {},
        .outputs = {{"scan", "range-data", "the latest scan"}},
        .tasks = {},
        .params = {ParamSpec::number("rate_hz", 10.0, 0.1, 200.0, "Hz", "scan rate"),
                   ParamSpec::integer("beams", 360, 1, 4096, "returns per layer"),
                   ParamSpec::integer("layers", 1, 1, 128, "scan layers (1 for a planar laser)"),
                   ParamSpec::integer("bits_per_return", 32, 8, 64, "bits on the wire per return"),
                   ParamSpec::number("cpu", 0.05, 0.0, 8.0, "cores", "processing for driver and filtering"),
                   ParamSpec::number("power", 8.0, 0.0, 200.0, "W", "electrical power while scanning")},
        .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "rate × beams × layers × bits"},
                        {ResourceOwner::kSelf, "cpu", "cpu", "driver processing"},
                        {ResourceOwner::kSelf, "energy", "energy", "sensor power"}},
    };
  }

  Status configure(ActionContext& ctx) override {
    const Parameters& p = ctx.params();
    period_ = 1.0 / p.number("rate_hz");
    bandwidth_mbps_ = p.number("rate_hz") * static_cast<double>(p.integer("beams") * p.integer("layers") *
                                                               p.integer("bits_per_return")) / 1e6;
    return {};
  }

  Status activate(ActionContext& ctx) override {
    if (ctx.devices().range_sensor == nullptr) {
      return Error(ErrorCode::kFailedPrecondition, "robot " + ctx.robot_id() + " has no range sensor");
    }
    next_ = ctx.now();
    return {};
  }

  Status step(ActionContext& ctx) override {
    if (ctx.now() + 1e-9 < next_) return {};
    next_ += period_;
    if (next_ < ctx.now()) next_ = ctx.now() + period_;  // fell behind: do not burst
    RangeSensor* sensor = ctx.devices().range_sensor;
    if (sensor == nullptr) return Error(ErrorCode::kFailedPrecondition, "range sensor disappeared");
    auto scan = sensor->scan(ctx.now());
    if (!scan) return {};  // a halted sensor produces nothing; consumers notice the silence
    return ctx.output_as("scan", std::move(*scan));
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    return {ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", bandwidth_mbps_),
            ConstraintFunction::constant(ResourceRef::self("cpu"), "cpu", p.number("cpu")),
            ConstraintFunction::constant(ResourceRef::self("energy"), "energy", p.number("power"))};
  }

 private:
  double period_ = 0.1;
  double bandwidth_mbps_ = 0.0;
  double next_ = 0.0;
};

}  // namespace

COMUTAR_PLUGIN("read_laser", registrar) { registrar.add_action<ReadLaser>(); }
