// Test plugin: a resource kind the core does not know. Radio channels are exclusive: ⊕ collects
// the channels in use, ≺ holds when no channel is used twice and no more are used than the radio has.
#include <algorithm>
#include <set>

#include <comutar/comutar.hpp>

namespace {

using namespace comutar;

struct Channels final : CustomResourceValue {
  std::vector<int> used;
  std::size_t budget = 0;  // meaningful for a capacity only
  std::string describe() const override {
    std::string s = "{";
    for (std::size_t i = 0; i < used.size(); ++i) s += (i ? "," : "") + std::to_string(used[i]);
    return s + "}";
  }
};

const Channels* as_channels(const ResourceValue& v) {
  const auto* p = std::get_if<std::shared_ptr<const CustomResourceValue>>(&v);
  return p == nullptr ? nullptr : dynamic_cast<const Channels*>(p->get());
}

class ChannelKind final : public ResourceKind {
 public:
  std::string_view name() const override { return "radio-channels"; }
  std::string_view codomain() const override { return "sets of channel numbers"; }
  std::string_view compose_symbol() const override { return "∪"; }
  ResourceValue identity() const override { return std::make_shared<const Channels>(); }
  ResourceValue compose(const ResourceValue& a, const ResourceValue& b) const override {
    auto out = std::make_shared<Channels>();
    out->used = as_channels(a)->used;
    const auto& more = as_channels(b)->used;
    out->used.insert(out->used.end(), more.begin(), more.end());
    return std::shared_ptr<const CustomResourceValue>(out);
  }
  bool fits(const ResourceValue& total, const ResourceValue& capacity) const override {
    const auto& used = as_channels(total)->used;
    std::set<int> unique(used.begin(), used.end());
    return unique.size() == used.size() && used.size() <= as_channels(capacity)->budget;
  }
  Result<ResourceValue> capacity_from(std::optional<double> number) const override {
    if (!number || *number < 0) return Error(ErrorCode::kInvalidArgument, "radio-channels needs a channel count");
    auto c = std::make_shared<Channels>();
    c->budget = static_cast<std::size_t>(*number);
    return ResourceValue(std::shared_ptr<const CustomResourceValue>(c));
  }
  Status check_value(const ResourceValue& v) const override {
    if (as_channels(v) == nullptr) return Error(ErrorCode::kInvalidArgument, "not a channel set");
    return {};
  }
  std::string describe(const ResourceValue& v) const override {
    const Channels* c = as_channels(v);
    if (c == nullptr) return "<not channels>";
    return c->budget > 0 ? std::to_string(c->budget) + " channels" : c->describe();
  }
};

class UseChannel final : public Action {
 public:
  static ActionManifest manifest() {
    return {.name = "use_channel",
            .description = "holds one radio channel",
            .params = {ParamSpec::integer("channel", 1, 1, 14, "channel number")},
            .constraints = {{ResourceOwner::kSelf, "radio", "radio-channels", "one channel"}}};
  }
  Status step(ActionContext&) override { return {}; }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    auto c = std::make_shared<Channels>();
    c->used = {static_cast<int>(ctx.params().integer("channel"))};
    return {ConstraintFunction::constant(ResourceRef::self("radio"), "radio-channels",
                                         std::shared_ptr<const CustomResourceValue>(c))};
  }
};

// The same on another robot's radio: a plugin-defined value that would have to travel.
class UseRemoteChannel final : public Action {
 public:
  static ActionManifest manifest() {
    return {.name = "use_remote_channel",
            .description = "holds one radio channel on another robot",
            .params = {ParamSpec::text("robot", "", "whose radio"), ParamSpec::integer("channel", 1, 1, 14, "channel number")},
            .constraints = {{ResourceOwner::kRobot, "radio", "radio-channels", "one channel there"}}};
  }
  Status step(ActionContext&) override { return {}; }
  std::vector<ConstraintFunction> constraints(const ActionContext& ctx) const override {
    auto c = std::make_shared<Channels>();
    c->used = {static_cast<int>(ctx.params().integer("channel"))};
    return {ConstraintFunction::constant(ResourceRef::on_robot(ctx.params().text("robot"), "radio"), "radio-channels",
                                         std::shared_ptr<const CustomResourceValue>(c))};
  }
};

}  // namespace

COMUTAR_PLUGIN("test_custom_kind", r) {
  r.add_resource_kind(std::make_shared<ChannelKind>());
  r.add_information_type({"channel-report", "which channels a radio hears", "comutar::msg::dds_::ChannelReport_", 64});
  r.add_action<UseChannel>();
  r.add_action<UseRemoteChannel>();
}
