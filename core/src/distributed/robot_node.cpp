#include "distributed/robot_node.hpp"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "dataplane/robot_state.hpp"
#include "model/format.hpp"
#include "model/version.hpp"
#include "comutar/types.hpp"

namespace comutar {

Record record_of(const Sample& sample, const std::string& robot_id) {
  Record r{sample, robot_id, std::nullopt};
  if (const auto* p = sample.get<RobotPose>()) {
    r.id = p->robot_id.empty() ? robot_id : p->robot_id;
    r.where = std::make_pair(p->pose.x, p->pose.y);
  } else if (const auto* d = sample.get<RangeData>()) {
    r.where = std::make_pair(d->origin.x, d->origin.y);
  } else if (const auto* b = sample.get<BoxPose>()) {
    r.id = b->box_id;
    r.where = std::make_pair(b->pose.x, b->pose.y);
  }
  return r;
}

Result<std::unique_ptr<RobotNode>> RobotNode::create(const RobotManifest& manifest, const Catalog& catalog,
                                                     Devices devices, const RobotNodeOptions& options,
                                                     QueryService::Clock clock) {
  std::unique_ptr<RobotNode> node(new RobotNode());
  node->types_ = &catalog.types();
  node->lease_ = options.dds.liveliness_lease;
  DataPlaneOptions dds = options.dds;
  if (dds.participant_name == "comutar") dds.participant_name = manifest.id;
  dds.auction_recipient = manifest.id;  // bids and offers for other robots are not sent here
  if (options.host != nullptr) {
    COMUTAR_ASSIGN_OR_RETURN(node->plane_, options.host->host(manifest.id));
  } else {
    COMUTAR_ASSIGN_OR_RETURN(node->plane_, DataPlane::create(dds, catalog.types()));
  }
  // A ROS 2 node named after the robot (its id is a ROS 2 name: the manifest checks it).
  COMUTAR_RETURN_IF_ERROR(node->plane_->advertise_ros_node(manifest.id, "/"));
  COMUTAR_ASSIGN_OR_RETURN(auto robot, Robot::compose(manifest, catalog, *node, devices));
  node->robot_ = std::move(robot);
  node->queries_ = std::make_unique<QueryService>(*node->plane_, catalog.types(), manifest.id, std::move(clock));

  RobotPresence presence;
  presence.robot_id = manifest.id;
  presence.version = version();
  for (const std::string& inst : node->robot_->instances()) {
    const ActionManifest* m = node->robot_->manifest_of(inst);
    RobotPresence::ActionInfo info{inst, m->name, {}, m->tasks, {}};
    if (!m->tasks.empty()) info.task_params = m->params;
    for (const Port& out : m->outputs) {
      // A port of type * carries what its instance's "type" parameter says (export_data).
      const std::string type = node->robot_->port_type(inst, out);
      info.output_types.push_back(type);
      if (type == kAnyType || !catalog.types().contains(type)) continue;
      // The database's rate and error come from the instance's parameters when it declares them.
      DatabaseMetadata meta{type, {manifest.id}, std::nullopt, 0.0, 0.0};
      for (const ActionInstanceSpec& spec : manifest.actions) {
        if (spec.name != inst) continue;
        const ParamSpec* rate = m->find_param("rate_hz");
        if (rate != nullptr) {
          auto it = spec.params.find("rate_hz");
          const ParamValue v = it != spec.params.end() ? it->second : rate->default_value;
          meta.rate_hz = std::holds_alternative<double>(v) ? std::get<double>(v)
                                                           : static_cast<double>(std::get<std::int64_t>(v));
        }
      }
      auto db = std::make_shared<SensorDatabase>(meta, options.database_depth, options.database_window);
      COMUTAR_RETURN_IF_ERROR(node->queries_->publish(inst, out.name, db));
      node->outputs_.push_back({inst, out.name});
    }
    presence.actions.push_back(std::move(info));
  }
  for (const auto& u : node->robot_->ledger().usage(0.0)) {
    const double* cap = std::get_if<double>(&u.capacity);
    presence.resources.push_back({u.resource, u.kind, cap ? std::optional<double>(*cap) : std::nullopt});
  }
  node->demands_ = std::make_unique<DemandExchange>(*node->plane_, *node->robot_, node->mutex_, catalog.kinds(),
                                                    [queries = node->queries_.get()] { return queries->now(); },
                                                    options.demands);
  node->participant_ = std::make_unique<AuctionParticipant>(*node->robot_, node->mutex_);
  node->presence_ = std::move(presence);
  node->market_options_ = options.market;
  if (options.join) COMUTAR_RETURN_IF_ERROR(node->join());
  return node;
}

Status RobotNode::join() {
  if (market_) return {};
  QueryService* queries = queries_.get();
  market_ = std::make_unique<DdsMarket>(*plane_, robot_->id(), participant_.get(), queries,
                                        [queries] { return queries->now(); }, market_options_);
  // Announced last: whoever sees the robot can auction to it.
  return plane_->announce(presence_);
}

void RobotNode::stop(Time t) {
  if (market_ && robot_) {
    // Said before the participant goes: its tasks are let go, and its last report, which says
    // nothing of them runs here, reaches the supervisor, whose fence on them then ends at once.
    (void)market_->let_go_of_tasks("the robot stops", t);
    {
      MutexLock lock(mutex_);
      market_->report_progress(*robot_, t);
    }
    (void)plane_->flush_auction(AuctionTopic::kProgress, 0.5);
  }
  market_.reset();  // no auction message is handled from here on
  if (demands_) demands_->stop();  // holders of demands on us are told
  if (robot_) {
    MutexLock lock(mutex_);
    robot_->shutdown(t);
  }
}

RobotNode::~RobotNode() {
  stop(queries_ ? queries_->now() : 0.0);
  participant_.reset();
  queries_.reset();  // stop answering before the robot and the plane go
  robot_.reset();
  plane_.reset();    // no DDS callback runs from here on
  demands_.reset();
}

DemandTarget* RobotNode::ledger_of_robot(std::string_view id) {
  if (!robot_) return nullptr;
  if (id == robot_->id()) return &robot_->ledger();
  return demands_ ? demands_->remote(id) : nullptr;
}

Status RobotNode::activate(const std::string& instance, Time t) {
  MutexLock lock(mutex_);
  return robot_->activate(instance, t);
}

ScriptEvent RobotNode::apply(const ScriptStep& step) {
  MutexLock lock(mutex_);
  return apply_script_step(*robot_, step);
}

namespace {

// What the robot says of itself on rt/comutar/robot_states (dataplane/robot_state.hpp).
RobotStateMessage state_of(const Robot& robot, Time t) {
  RobotStateMessage s;
  s.robot_id = robot.id();
  s.mission_time = t;
  for (const std::string& inst : robot.instances()) {
    auto st = robot.state(inst);
    if (!st) continue;
    const auto& stalled = robot.last_motion().stalled;
    const bool held_back = *st == ActionState::kActive && std::ranges::find(stalled, inst) != stalled.end();
    RobotStateMessage::Action a{inst, held_back ? "stalled" : to_string(*st), {}};
    for (const Robot::InputLink& link : robot.input_links(inst)) a.inputs.push_back({link.port, link.source});
    s.actions.push_back(std::move(a));
  }
  const ResourceLedger& ledger = robot.ledger();
  const auto holds = ledger.holds(t);
  for (const ResourceUsage& u : ledger.usage(t)) {
    RobotStateMessage::Resource r;
    r.name = u.resource;
    r.kind = u.kind;
    if (const double* cap = std::get_if<double>(&u.capacity)) r.capacity = *cap;
    if (!std::holds_alternative<std::shared_ptr<const CustomResourceValue>>(u.load)) r.load = u.load;
    if (auto kind = ledger.kind_of(u.resource)) r.text = kind->describe(u.load);
    for (const ResourceLedger::Hold& h : holds) {
      if (h.resource == u.resource) r.holds.push_back({h.holder, h.resource, u.kind, h.value});
    }
    s.resources.push_back(std::move(r));
  }
  const MotionReport& w = robot.last_motion();
  auto n = [](std::size_t k) { return static_cast<std::uint32_t>(k); };
  s.sampled = n(w.sampled);
  s.outside = n(w.outside);
  s.blocked = n(w.blocked);
  s.refused = n(w.refused);
  s.admissible = n(w.admissible);
  s.stopped_because = w.stopped_because;
  s.footprint_radius = robot.motion_settings().footprint_radius;
  return s;
}

}  // namespace

void RobotNode::step(Time t) {
  if (market_) (void)market_->before_step(t);  // before anything moves
  MutexLock lock(mutex_);
  robot_->step(t);
  demands_->tick(t);
  for (Output& o : outputs_) {
    auto s = robot_->latest(o.instance, o.port);
    if (!s || s->stamp() <= o.last_stamp) continue;
    o.last_stamp = s->stamp();
    if (queries_->feed(o.instance, o.port, record_of(*s, robot_->id())).ok()) ++o.count;
  }
  // Tasks it runs members of, twice a second of mission time, and of wall clock when the
  // simulation runs slower than real time: holder leases are wall clock.
  const auto wall = std::chrono::steady_clock::now();
  if (market_ && (t + 1e-9 >= next_report_ || wall - last_report_wall_ >= std::chrono::milliseconds(500))) {
    next_report_ = t + 0.5;
    last_report_wall_ = wall;
    market_->report_progress(*robot_, t);
    publish_state(t);
  }
  queries_->tick();
}

void RobotNode::publish_state(Time t) {
  auto topic = plane_->robot_states();
  Status published = topic.ok() ? (*topic)->publish(state_of(*robot_, t)) : Status(topic.error());
  if (!published.ok() && !state_error_logged_) {  // once: the dashboard misses it, the robot works on
    spdlog::warn("[{}] {}", robot_->id(), published.message());
    state_error_logged_ = true;
  }
}

std::vector<std::string> RobotNode::resumed_after(double paused, Time t, Time last_ran) {
  if (!market_ || paused < lease_) return {};
  return market_->let_go_of_tasks("this process did not run for " + format_fixed(paused, 1) + " s since t=" +
                                      format_fixed(last_ran, 2) + ", past its lease of " + format_number(lease_) +
                                      " s (the task may be another robot's now)",
                                  t);
}

std::size_t RobotNode::published(const std::string& instance, const std::string& port) const {
  for (const Output& o : outputs_) {
    if (o.instance == instance && o.port == port) return o.count;
  }
  return 0;
}

}  // namespace comutar
