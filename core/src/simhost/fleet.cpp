#include "simhost/fleet.hpp"

#include <cmath>
#include <set>

#include "model/format.hpp"
#include "security/identity.hpp"
#include "simhost/sim_clock.hpp"
#include "simhost/sim_run.hpp"

namespace comutar::simhost {

Result<std::vector<FleetRobot>> fleet_copies(const std::vector<RobotManifest>& manifests, std::size_t copies) {
  if (copies == 0) return Error(ErrorCode::kInvalidArgument, "a fleet needs at least one copy of each robot");
  std::vector<FleetRobot> out;
  std::set<std::string> ids;
  for (const RobotManifest& m : manifests) {
    for (std::size_t k = 1; k <= copies; ++k) {
      FleetRobot r{m, std::nullopt};
      if (copies > 1) r.manifest.id = m.id + "_" + std::to_string(k);
      if (!ids.insert(r.manifest.id).second) {
        return Error(ErrorCode::kInvalidArgument, "robot id '" + r.manifest.id + "' is in the fleet twice");
      }
      out.push_back(std::move(r));
    }
  }
  return out;
}

// A robot at its pose, or at the next free spot of a grid over the world (rows of `spacing`
// from its lower left corner): a spot whose disc meets a wall, an obstacle, a box or another
// robot is passed over.
Status Fleet::place(const FleetRobot& robot, const FleetOptions& options, std::size_t& next_spot) {
  const sim::WorldSpec& w = options.world;
  if (robot.pose) {
    Status s = sim_->add_robot(body_of(robot.manifest, *robot.pose));
    if (!s.ok()) return Error(s.error().code(), "robot '" + robot.manifest.id + "': " + s.message());
    return {};
  }
  const double d = options.spacing;
  const auto columns = static_cast<std::size_t>(std::max(0.0, std::floor((w.x1 - w.x0) / d)));
  const auto rows = static_cast<std::size_t>(std::max(0.0, std::floor((w.y1 - w.y0) / d)));
  for (; next_spot < columns * rows; ++next_spot) {
    const double x = w.x0 + d * (static_cast<double>(next_spot % columns) + 0.5);
    const double y = w.y0 + d * (static_cast<double>(next_spot / columns) + 0.5);
    if (sim_->add_robot(body_of(robot.manifest, Pose2D{x, y, 0.0})).ok()) {
      ++next_spot;
      return {};
    }
  }
  return Error(ErrorCode::kInvalidArgument, "no free place for robot '" + robot.manifest.id + "' in world '" + w.name +
                                                "' on a grid of " + format_number(d) + " m (" + std::to_string(columns * rows) +
                                                " spots): a larger world, a smaller --spacing, or fewer robots");
}

namespace {

// Under DDS Security, robot `id`'s own participant, with the identity <identities>/<id>, whose
// certificate must name it: its peers drop what another name says.
Result<DataPlaneOptions> secured_participant(const FleetOptions& options, const std::string& id) {
  DataPlaneOptions dds = options.dds;
  dds.security = (options.identities / id).string();
  dds.participant_name = id;
  auto identity = security::load_identity(dds.security);
  if (!identity) {
    return Error(identity.error().code(), "robot '" + id + "': " + identity.error().message() +
                                              " (a secured fleet takes each robot's identity from " +
                                              (options.identities / "<robot id>").string() + ")");
  }
  if (identity->name != id) {
    return Error(ErrorCode::kInvalidArgument, "robot '" + id + "': the certificate in " + dds.security + " names '" +
                                                  identity->name + "': its peers would drop all it says");
  }
  return dds;
}

}  // namespace

Result<std::unique_ptr<Fleet>> Fleet::create(std::vector<FleetRobot> robots, const Catalog& catalog, const FleetOptions& options) {
  if (robots.empty()) return Error(ErrorCode::kInvalidArgument, "a fleet needs at least one robot");
  if (!(options.spacing > 0) || !std::isfinite(options.spacing)) {
    return Error(ErrorCode::kInvalidArgument, "the fleet's spacing must be a positive number of metres");
  }
  std::unique_ptr<Fleet> fleet(new Fleet());
  const bool secured = !options.identities.empty();
  DataPlaneOptions dds = options.dds;
  if (!secured) {
    if (dds.participant_name == "comutar") dds.participant_name = "fleet";
    dds.auction_recipient.clear();  // each robot takes what is for it (DataPlane::host)
    dds.hosting = true;             // and the participant only what is for one of them
    COMUTAR_ASSIGN_OR_RETURN(fleet->host_, DataPlane::create(dds, catalog.types()));
  }
  fleet->options_ = options;
  fleet->sim_ = std::make_unique<sim::Simulator>(options.world, options.time_step, options.seed);
  std::size_t next_spot = 0;
  if (!options.sim_bridge) {
    for (const FleetRobot& r : robots) COMUTAR_RETURN_IF_ERROR(fleet->place(r, options, next_spot));
  }
  RobotNodeOptions node_options;
  node_options.dds = dds;
  node_options.market = options.market;
  node_options.host = fleet->host_.get();
  node_options.join = !options.sim_bridge;  // a body over DDS comes first (attach_bodies)
  for (const FleetRobot& r : robots) {
    const Devices devices = options.sim_bridge ? Devices{} : fleet->sim_->devices(r.manifest.id);
    if (secured) {
      COMUTAR_ASSIGN_OR_RETURN(node_options.dds, secured_participant(options, r.manifest.id));
      node_options.host = nullptr;
    }
    auto node = RobotNode::create(r.manifest, catalog, devices, node_options, [clock = fleet->clock_] { return clock->load(); });
    if (!node) return Error(node.error().code(), "robot '" + r.manifest.id + "': " + node.error().message());
    if (!options.sim_bridge) (*node)->robot().enable_motion(motion_of(r.manifest, options.world));
    auto script = RobotScript::load(options.script, **node);
    if (!script) return script.error();
    fleet->scripts_.push_back(std::move(*script));
    fleet->nodes_.push_back(std::move(*node));
  }
  return fleet;
}

std::vector<DataPlane*> Fleet::participants() {
  if (host_) return {host_.get()};
  std::vector<DataPlane*> out;
  for (auto& n : nodes_) out.push_back(&n->plane());
  return out;
}

std::string Fleet::describe() {
  if (host_) return host_->describe();
  return "a participant per robot (DDS Security: a certificate names one robot), the first " + nodes_.front()->plane().describe();
}

Status Fleet::attach_bodies(double wait, const std::atomic<bool>* stop) {
  if (!options_.sim_bridge) return {};
  COMUTAR_RETURN_IF_ERROR(follow_clock(*participants().front(), clock_, wait, options_.dds.domain_id, stop));
  for (auto& node : nodes_) {  // every robot's topics first: they are discovered together
    const std::string id = node->robot().id();
    Ros2BodyOptions o;
    o.time_step = options_.time_step;
    o.sim_bridge = true;
    if (!options_.map_from_topic) o.world = options_.world;
    o.stop = stop;
    auto body = Ros2Body::attach(*node, node->robot().manifest(), std::move(o), [clock = clock_] { return clock->load(); },
                                 [this, id](const std::string& line) {
                                   if (say_) say_(id, line);
                                 });
    if (!body) return Error(body.error().code(), "robot '" + id + "': " + body.error().message());
    bodies_.push_back(std::move(*body));
  }
  const auto by = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(wait));
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const std::string id = nodes_[i]->robot().id();
    Status ready = bodies_[i]->ready(by, wait, options_.dds.domain_id);
    if (!ready.ok()) return Error(ready.error().code(), "robot '" + id + "': " + ready.message());
    COMUTAR_RETURN_IF_ERROR(nodes_[i]->join());
  }
  return {};
}

Fleet::~Fleet() {
  stop();
  nodes_.clear();  // before the participant that hosts them
}

void Fleet::step() {
  sim_->step();
  clock_->store(sim_->time());
  step_at(sim_->time());
}

void Fleet::step_at(double t) {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    RobotNode& n = *nodes_[i];
    if (i < bodies_.size()) bodies_[i]->watch(t);
    scripts_[i].run_due(n, t, t, [this, &n](const std::string& line) {
      if (say_) say_(n.robot().id(), line);
    });
    n.step(t);
  }
}

// The robots stop (their last commands go out), then their bodies' devices go, then (when the
// fleet is destroyed) the nodes.
void Fleet::stop() {
  if (stopped_) return;
  stopped_ = true;
  for (auto& n : nodes_) n->stop(time());
  for (auto& b : bodies_) b->detach();
}

}  // namespace comutar::simhost
