#include "dispatch/fleet_view.hpp"

#include <cmath>

#include <spdlog/spdlog.h>

#include "comutar/query.hpp"

namespace comutar {

namespace {

using json = nlohmann::json;
using SteadyClock = std::chrono::steady_clock;

// Newest poses of every robot and every box seen, for as long as the dashboard runs.
constexpr const char* kPoseQuery = "ROBOT_POSE,ANY,[0:-1s],ANY,10Hz,ANY,24h";
constexpr const char* kBoxQuery = "BOX_POSE,ANY,[0:-1s],ANY,10Hz,ANY,24h";

double seconds_since(SteadyClock::time_point then) {
  return std::chrono::duration<double>(SteadyClock::now() - then).count();
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json region_json(const Region& r) {
  json out{{"nowhere", r.is_nowhere()}, {"stay_in", nullptr}, {"keep_out", json::array()}};
  if (const auto& b = r.bounds()) out["stay_in"] = {b->x0, b->x1, b->y0, b->y1};
  for (const Disc& d : r.keep_out_discs()) out["keep_out"].push_back({{"x", d.x}, {"y", d.y}, {"r", d.radius}});
  return out;
}

// A value as the page draws it: {"amount"} for a scalar, {"region"} for a position.
void put_value(json& into, const ResourceValue& v) {
  if (const double* x = std::get_if<double>(&v)) into["amount"] = number_or_null(*x);
  if (const Region* r = std::get_if<Region>(&v)) into["region"] = region_json(*r);
}

json resources_json(const RobotPresence& presence, const std::optional<RobotStateMessage>& state) {
  json out = json::array();
  if (state) {
    for (const RobotStateMessage::Resource& r : state->resources) {
      json j{{"name", r.name}, {"kind", r.kind}, {"text", r.text}, {"holds", json::array()}};
      j["capacity"] = r.capacity ? json(*r.capacity) : json(nullptr);
      if (r.load) put_value(j, *r.load);
      for (const DemandMessage::Value& h : r.holds) {
        json hold{{"holder", h.holder}};
        // A demand of another robot's action on this robot's resource: a teammate's.
        hold["teammate"] = h.holder.rfind(state->robot_id + "/", 0) != 0;
        put_value(hold, h.value);
        j["holds"].push_back(std::move(hold));
      }
      out.push_back(std::move(j));
    }
    return out;
  }
  for (const RobotPresence::ResourceInfo& r : presence.resources) {  // before its first state
    out.push_back({{"name", r.name}, {"kind", r.kind}, {"capacity", r.capacity ? json(*r.capacity) : json(nullptr)},
                   {"holds", json::array()}});
  }
  return out;
}

json actions_json(const RobotPresence& presence, const std::optional<RobotStateMessage>& state) {
  json out = json::array();
  for (const RobotPresence::ActionInfo& a : presence.actions) {
    std::string st = "unknown";
    json inputs = json::array();
    if (state) {
      for (const RobotStateMessage::Action& s : state->actions) {
        if (s.instance != a.instance) continue;
        st = s.state;
        for (const auto& in : s.inputs) inputs.push_back({{"port", in.port}, {"source", in.source}});
      }
    }
    json params = json::array();
    for (const ParamSpec& p : a.task_params) {
      params.push_back({{"name", p.name}, {"type", to_string(p.type)}, {"min", p.min ? json(*p.min) : json(nullptr)},
                        {"max", p.max ? json(*p.max) : json(nullptr)}});
    }
    out.push_back({{"instance", a.instance}, {"action", a.action}, {"state", st}, {"tasks", a.tasks}, {"params", params},
                   {"inputs", inputs}});
  }
  return out;
}

}  // namespace

FleetView::FleetView(DataPlane& plane, const InformationTypeRegistry& types, std::string id)
    : plane_(plane), queries_(plane, types, std::move(id)) {}

Result<std::unique_ptr<FleetView>> FleetView::start(DataPlane& plane, const InformationTypeRegistry& types,
                                                    std::string id) {
  std::unique_ptr<FleetView> view(new FleetView(plane, types, std::move(id)));
  COMUTAR_ASSIGN_OR_RETURN(RobotStateTopic * states, plane.robot_states());
  FleetView* raw = view.get();
  COMUTAR_RETURN_IF_ERROR(states->on_state([raw](const RobotStateMessage& s) {
    std::lock_guard<std::mutex> lock(raw->mutex_);
    raw->robots_[s.robot_id].state = s;
  }));
  view->poller_ = std::thread([raw] { raw->poll_loop(); });
  return view;
}

FleetView::~FleetView() {
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (poller_.joinable()) poller_.join();
  if (auto states = plane_.robot_states(); states.ok()) (void)(*states)->on_state({});
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [topic, feed] : pose_feeds_) feed->close();
}

void FleetView::poll_loop() {
  static const Query robots = *parse_query(kPoseQuery);
  static const Query boxes = *parse_query(kBoxQuery);
  while (!stop_) {
    ask_poses(robots);
    ask_poses(boxes);
    std::unique_lock<std::mutex> lock(wake_mutex_);
    wake_.wait_for(lock, std::chrono::duration<double>(kPoseQueryPeriod), [this] { return stop_.load(); });
  }
}

// Connects to every producer of `query`'s poses not connected yet (a robot that came, or came back).
void FleetView::ask_poses(const Query& query) {
  auto answers = queries_.ask(query, 0.5);
  if (!answers) return;
  for (const QueryAnswerMessage& a : *answers) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = pose_feeds_.find(a.topic);
      if (it != pose_feeds_.end() && it->second->open() && it->second->matched_writers() > 0) continue;
    }
    ReaderEvents events;
    events.on_sample = [this](const Sample& s) { note_pose(s); };
    auto feed = queries_.connect(query, a, std::move(events), true);
    if (!feed) {
      spdlog::debug("fleet view: {}", feed.error().message());
      continue;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    pose_feeds_[a.topic] = std::move(*feed);
  }
}

void FleetView::note_pose(const Sample& sample) {
  if (const auto* b = sample.get<BoxPose>(); b != nullptr && !b->box_id.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    boxes_[b->box_id] = {*b, SteadyClock::now()};
    return;
  }
  const auto* p = sample.get<RobotPose>();
  if (p == nullptr || p->robot_id.empty()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  Robot& r = robots_[p->robot_id];
  r.pose = *p;
  r.pose_at = SteadyClock::now();
}

json FleetView::boxes() {
  std::lock_guard<std::mutex> lock(mutex_);
  json out = json::array();
  for (const auto& [id, b] : boxes_) {
    out.push_back({{"id", id}, {"x", b.pose.pose.x}, {"y", b.pose.pose.y}, {"theta", b.pose.pose.theta},
                   {"length", b.pose.length}, {"width", b.pose.width}, {"age", seconds_since(b.at)}});
  }
  return out;
}

json FleetView::robots() {
  const std::vector<RobotPresence> present = plane_.robots();
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [id, r] : robots_) r.present = false;
  for (const RobotPresence& p : present) {
    Robot& r = robots_[p.robot_id];
    r.presence = p;
    r.present = true;
    r.last_present = SteadyClock::now();
  }
  json out = json::array();
  for (const auto& [id, r] : robots_) {
    if (r.presence.robot_id.empty()) continue;  // a state or a pose of a robot never present
    json j{{"id", id}, {"present", r.present}, {"version", r.presence.version}};
    j["left_ago"] = r.present ? json(nullptr) : json(seconds_since(r.last_present));
    j["actions"] = actions_json(r.presence, r.state);
    j["resources"] = resources_json(r.presence, r.state);
    j["pose"] = nullptr;
    if (r.pose) {
      j["pose"] = {{"x", r.pose->pose.x}, {"y", r.pose->pose.y}, {"theta", r.pose->pose.theta}, {"age", seconds_since(r.pose_at)}};
    }
    j["window"] = nullptr;
    if (r.state) {
      const RobotStateMessage& s = *r.state;
      j["window"] = {{"sampled", s.sampled}, {"outside", s.outside}, {"blocked", s.blocked},
                     {"refused", s.refused}, {"admissible", s.admissible}};
      j["mission_time"] = s.mission_time;
      j["stopped_because"] = s.stopped_because;
      j["footprint_radius"] = s.footprint_radius;
    }
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace comutar
