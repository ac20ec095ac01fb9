// relay_data (paper §III-D, Fig. 5): sends a data stream of this robot to a base station through
// a gateway robot. Coordination is its constraint functions on the gateway: a share of the
// gateway's bandwidth, and a region the gateway must stay in to keep the link to the base up.
#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

class RelayData final : public Action {
 public:
  static ActionManifest manifest() {
    return {
        .name = "relay_data",
        .description = "streams data to a base station through a gateway robot",
        .inputs = {},
        .outputs = {},
        .tasks = {"relay-data"},
        .params = {ParamSpec::text("gateway", "", "id of the robot that forwards the stream"),
                   ParamSpec::number("rate_hz", 10.0, 0.1, 1000.0, "Hz", "samples per second"),
                   ParamSpec::number("sample_kbit", 100.0, 0.001, 1e6, "kbit", "size of one sample"),
                   ParamSpec::number("base_x", 0.0, -1e6, 1e6, "m", "base station position"),
                   ParamSpec::number("base_y", 0.0, -1e6, 1e6, "m", "base station position"),
                   ParamSpec::number("link_range", 10.0, 0.1, 1e4, "m", "how far the gateway may be from the base")},
        .constraints = {{ResourceOwner::kSelf, "bandwidth", "bandwidth", "the stream, sent"},
                        {ResourceOwner::kRobot, "bandwidth", "bandwidth", "the stream, forwarded by the gateway"},
                        {ResourceOwner::kRobot, "position", "position", "the gateway stays within link range of the base"}},
    };
  }

  Status configure(ActionContext& ctx) override {
    const std::string& gw = ctx.params().text("gateway");
    if (gw.empty()) return Error(ErrorCode::kInvalidArgument, "parameter 'gateway' must name a robot");
    if (gw == ctx.robot_id()) return Error(ErrorCode::kInvalidArgument, "a robot cannot be its own gateway");
    return {};
  }

  Status step(ActionContext& /*ctx*/) override {
    ++steps_;
    return {};
  }

  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    const Parameters& p = ctx.params();
    const std::string gw = p.text("gateway");
    const double mbps = p.number("rate_hz") * p.number("sample_kbit") / 1000.0;
    const double r = p.number("link_range");
    const double bx = p.number("base_x");
    const double by = p.number("base_y");
    return {ConstraintFunction::constant(ResourceRef::self("bandwidth"), "bandwidth", mbps),
            ConstraintFunction::constant(ResourceRef::on_robot(gw, "bandwidth"), "bandwidth", mbps),
            ConstraintFunction::constant(ResourceRef::on_robot(gw, "position"), "position",
                                         Region::box(bx - r, bx + r, by - r, by + r))};
  }

  double cost_estimate(const TaskSpec& /*task*/, const ActionContext& ctx) const override {
    return ctx.params().number("rate_hz") * ctx.params().number("sample_kbit") / 1000.0;
  }

 private:
  long steps_ = 0;
};

}  // namespace

COMUTAR_PLUGIN("relay_data", registrar) { registrar.add_action<RelayData>(); }
