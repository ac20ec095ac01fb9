#include "dds/framework_codec.hpp"

#include <cmath>
#include <cstdint>
#include <utility>

namespace comutar {

msg::QueryRequest to_wire(const QueryRequestMessage& r) {
  msg::QueryRequest m;
  m.query_id(r.query_id);
  m.consumer(r.consumer);
  m.query(r.query);
  m.deadline(r.deadline);
  return m;
}

QueryRequestMessage from_wire(const msg::QueryRequest& m) { return {m.query_id(), m.consumer(), m.query(), m.deadline()}; }

msg::QueryAnswer to_wire(const QueryAnswerMessage& a) {
  msg::QueryAnswer m;
  m.query_id(a.query_id);
  m.producer(a.producer);
  m.instance(a.instance);
  m.topic(a.topic);
  m.type_name(a.type_name);
  m.accepted(a.accepted);
  m.reason(a.reason);
  m.rate_hz(a.rate_hz);
  m.cost(a.cost);
  return m;
}

QueryAnswerMessage from_wire(const msg::QueryAnswer& m) {
  return {m.query_id(), m.producer(), m.instance(), m.topic(), m.type_name(), m.accepted(), m.reason(), m.rate_hz(),
          m.cost()};
}

std::optional<msg::DemandValue> value_to_wire(const DemandMessage::Value& v) {
  msg::DemandValue w;
  w.holder(v.holder);
  w.resource(v.resource);
  w.kind(v.kind);
  if (const double* amount = std::get_if<double>(&v.value)) {
    w.scalar(true);
    w.amount(*amount);
  } else if (const Region* region = std::get_if<Region>(&v.value)) {
    w.nowhere(region->is_nowhere());
    if (const auto& b = region->bounds()) w.stay_in({b->x0, b->x1, b->y0, b->y1});
    std::vector<double> discs;
    for (const Disc& disc : region->keep_out_discs()) discs.insert(discs.end(), {disc.x, disc.y, disc.radius});
    w.keep_out(std::move(discs));
  } else {
    return std::nullopt;
  }
  return w;
}

DemandMessage::Value value_from_wire(const msg::DemandValue& w) {
  DemandMessage::Value v{w.holder(), w.resource(), w.kind(), 0.0};
  if (w.scalar()) {
    v.value = w.amount();
    return v;
  }
  Region region = w.nowhere() ? Region::nowhere() : Region::everywhere();
  if (w.stay_in().size() == 4) {
    region = region.intersect(Region::box(w.stay_in()[0], w.stay_in()[1], w.stay_in()[2], w.stay_in()[3]));
  }
  for (std::size_t i = 0; i + 2 < w.keep_out().size(); i += 3) {
    region.keep_out({w.keep_out()[i], w.keep_out()[i + 1], w.keep_out()[i + 2]});
  }
  v.value = std::move(region);
  return v;
}

Result<msg::DemandMessage> to_wire(const DemandMessage& d) {
  msg::DemandMessage m;
  m.kind(static_cast<msg::DemandKind>(d.kind));
  m.request_id(d.request_id);
  m.sender(d.sender);
  m.owner(d.owner);
  m.holder(d.holder);
  for (const DemandMessage::Value& v : d.demands) {
    auto w = value_to_wire(v);
    if (!w) {
      return Error(ErrorCode::kInvalidArgument, "the demand on " + v.resource + "@" + d.owner + " is a plugin-defined " +
                                                    v.kind + " value, which cannot travel to another robot");
    }
    m.demands().push_back(std::move(*w));
  }
  m.admitted(d.admitted);
  m.refusals(d.refusals);
  m.explanations(d.explanations);
  m.reason(d.reason);
  return m;
}

std::optional<DemandMessage> from_wire(const msg::DemandMessage& m) {
  if (static_cast<std::uint32_t>(m.kind()) > static_cast<std::uint32_t>(msg::DemandKind::REVOKE)) return std::nullopt;
  DemandMessage d;
  d.kind = static_cast<DemandKind>(m.kind());
  d.request_id = m.request_id();
  d.sender = m.sender();
  d.owner = m.owner();
  d.holder = m.holder();
  for (const msg::DemandValue& w : m.demands()) d.demands.push_back(value_from_wire(w));
  d.admitted = m.admitted();
  d.refusals = m.refusals();
  d.explanations = m.explanations();
  d.reason = m.reason();
  return d;
}

msg::ParamInfo param_to_wire(const ParamSpec& p) {
  msg::ParamInfo m;
  m.name(p.name);
  m.type(to_string(p.type));
  m.min(p.min.value_or(std::nan("")));
  m.max(p.max.value_or(std::nan("")));
  return m;
}

std::optional<ParamSpec> param_from_wire(const msg::ParamInfo& m) {
  ParamSpec p;
  p.name = m.name();
  bool known = false;
  for (ParamType t : {ParamType::kBool, ParamType::kInt, ParamType::kDouble, ParamType::kString}) {
    if (m.type() == to_string(t)) {
      p.type = t;
      known = true;
    }
  }
  if (!known) return std::nullopt;
  if (!std::isnan(m.min())) p.min = m.min();
  if (!std::isnan(m.max())) p.max = m.max();
  return p;
}

msg::RobotAnnouncement to_wire(const RobotPresence& robot) {
  msg::RobotAnnouncement a;
  a.robot_id(robot.robot_id);
  for (const auto& act : robot.actions) {
    msg::ActionInfo info;
    info.instance(act.instance);
    info.action(act.action);
    info.output_types(act.output_types);
    info.tasks(act.tasks);
    for (const ParamSpec& ps : act.task_params) info.task_params().push_back(param_to_wire(ps));
    a.actions().push_back(info);
  }
  for (const auto& res : robot.resources) {
    msg::ResourceInfo info;
    info.name(res.name);
    info.kind(res.kind);
    info.capacity(res.capacity ? *res.capacity : std::nan(""));
    a.resources().push_back(info);
  }
  a.comutar_version(robot.version);
  return a;
}

RobotPresence from_wire(const msg::RobotAnnouncement& a) {
  RobotPresence p;
  p.robot_id = a.robot_id();
  p.version = a.comutar_version();
  for (const auto& act : a.actions()) {
    RobotPresence::ActionInfo action{act.instance(), act.action(), act.output_types(), act.tasks(), {}};
    for (const auto& w : act.task_params()) {
      if (auto ps = param_from_wire(w)) action.task_params.push_back(*ps);
    }
    p.actions.push_back(std::move(action));
  }
  for (const auto& res : a.resources()) {
    p.resources.push_back({res.name(), res.kind(),
                           std::isnan(res.capacity()) ? std::nullopt : std::optional<double>(res.capacity())});
  }
  return p;
}

msg::RobotState to_wire(const RobotStateMessage& s) {
  msg::RobotState m;
  m.robot_id(s.robot_id);
  m.mission_time(s.mission_time);
  for (const auto& a : s.actions) {
    msg::ActionStateInfo w;
    w.instance(a.instance);
    w.state(a.state);
    for (const auto& in : a.inputs) {
      msg::InputLink link;
      link.port(in.port);
      link.source(in.source);
      w.inputs().push_back(std::move(link));
    }
    m.actions().push_back(std::move(w));
  }
  for (const auto& r : s.resources) {
    msg::ResourceState w;
    w.name(r.name);
    w.kind(r.kind);
    w.capacity(r.capacity.value_or(std::nan("")));
    w.text(r.text);
    if (r.load) {
      if (auto v = value_to_wire({"", r.name, r.kind, *r.load})) {
        w.travels(true);
        w.load(std::move(*v));
      }
    }
    for (const DemandMessage::Value& h : r.holds) {
      if (auto v = value_to_wire(h)) w.holds().push_back(std::move(*v));
    }
    m.resources().push_back(std::move(w));
  }
  m.sampled(s.sampled);
  m.outside(s.outside);
  m.blocked(s.blocked);
  m.refused(s.refused);
  m.admissible(s.admissible);
  m.stopped_because(s.stopped_because);
  m.footprint_radius(s.footprint_radius);
  return m;
}

RobotStateMessage from_wire(const msg::RobotState& m) {
  RobotStateMessage s;
  s.robot_id = m.robot_id();
  s.mission_time = m.mission_time();
  for (const auto& a : m.actions()) {
    RobotStateMessage::Action action{a.instance(), a.state(), {}};
    for (const auto& in : a.inputs()) action.inputs.push_back({in.port(), in.source()});
    s.actions.push_back(std::move(action));
  }
  for (const auto& w : m.resources()) {
    RobotStateMessage::Resource r;
    r.name = w.name();
    r.kind = w.kind();
    if (!std::isnan(w.capacity())) r.capacity = w.capacity();
    if (w.travels()) r.load = value_from_wire(w.load()).value;
    r.text = w.text();
    for (const auto& h : w.holds()) r.holds.push_back(value_from_wire(h));
    s.resources.push_back(std::move(r));
  }
  s.sampled = m.sampled();
  s.outside = m.outside();
  s.blocked = m.blocked();
  s.refused = m.refused();
  s.admissible = m.admissible();
  s.stopped_because = m.stopped_because();
  s.footprint_radius = m.footprint_radius();
  return s;
}

}  // namespace comutar
