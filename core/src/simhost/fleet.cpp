#include "simhost/fleet.hpp"

#include <cmath>
#include <set>

#include "model/format.hpp"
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

Result<std::unique_ptr<Fleet>> Fleet::create(std::vector<FleetRobot> robots, const Catalog& catalog, const FleetOptions& options) {
  if (robots.empty()) return Error(ErrorCode::kInvalidArgument, "a fleet needs at least one robot");
  if (!(options.spacing > 0) || !std::isfinite(options.spacing)) {
    return Error(ErrorCode::kInvalidArgument, "the fleet's spacing must be a positive number of metres");
  }
  std::unique_ptr<Fleet> fleet(new Fleet());
  DataPlaneOptions dds = options.dds;
  if (dds.participant_name == "comutar") dds.participant_name = "fleet";
  dds.auction_recipient.clear();  // each robot takes what is for it (DataPlane::host)
  dds.hosting = true;             // and the participant only what is for one of them
  COMUTAR_ASSIGN_OR_RETURN(fleet->host_, DataPlane::create(dds, catalog.types()));
  fleet->sim_ = std::make_unique<sim::Simulator>(options.world, options.time_step, options.seed);
  std::size_t next_spot = 0;
  for (const FleetRobot& r : robots) COMUTAR_RETURN_IF_ERROR(fleet->place(r, options, next_spot));
  RobotNodeOptions node_options;
  node_options.dds = dds;
  node_options.market = options.market;
  node_options.host = fleet->host_.get();
  for (const FleetRobot& r : robots) {
    auto node = RobotNode::create(r.manifest, catalog, fleet->sim_->devices(r.manifest.id), node_options,
                                  [clock = fleet->clock_] { return clock->load(); });
    if (!node) return Error(node.error().code(), "robot '" + r.manifest.id + "': " + node.error().message());
    (*node)->robot().enable_motion(motion_of(r.manifest, options.world));
    fleet->nodes_.push_back(std::move(*node));
  }
  return fleet;
}

Fleet::~Fleet() {
  stop();
  nodes_.clear();  // before the participant that hosts them
}

void Fleet::step() {
  sim_->step();
  clock_->store(sim_->time());
  for (auto& n : nodes_) n->step(sim_->time());
}

void Fleet::stop() {
  if (stopped_) return;
  stopped_ = true;
  for (auto& n : nodes_) n->stop(time());
}

}  // namespace comutar::simhost
