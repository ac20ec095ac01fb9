// What the dashboard shows of the fleet (docs/dashboard.md), from the framework's own topics,
// so it is the same with real robots as in the simulator:
//   - robots from their presence (actions, resources, capacities), marked as left when it goes,
//     never removed;
//   - robot and box poses through the query protocol: `ROBOT_POSE,ANY,...` and `BOX_POSE,ANY,...`
//     asked every two seconds, each new producer connected (latest sample only);
//   - each robot's actions' states, resource loads and Fig. 8 window from rt/comutar/robot_states.
// Threads: the poller's (asks and connects), DDS threads (states, poses) and the HTTP threads
// that take snapshots; everything is under one mutex.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "comutar/types.hpp"
#include "dataplane/data_plane.hpp"
#include "dataplane/query_service.hpp"
#include "dataplane/robot_state.hpp"

namespace comutar {

class FleetView {
 public:
  static constexpr double kPoseQueryPeriod = 2.0;  // s between pose queries (new producers)

  // Reads `plane` (whose on_query / on_answer it takes, through its query service).
  static Result<std::unique_ptr<FleetView>> start(DataPlane& plane, const InformationTypeRegistry& types, std::string id);
  ~FleetView();
  FleetView(const FleetView&) = delete;
  FleetView& operator=(const FleetView&) = delete;

  // Every robot ever seen: {"id", "present", "left_ago", "actions": [{instance, action, state}],
  // "resources": [{name, kind, capacity, load, text, region, holds: [{holder, amount|region, teammate}]}],
  // "pose": {x, y, theta, age} | null, "window": {sampled, ..., admissible}, "version"}.
  nlohmann::json robots();
  // Every box a robot saw: {"id", "x", "y", "theta", "length", "width", "age"}.
  nlohmann::json boxes();

 private:
  struct Robot {
    RobotPresence presence;
    bool present = false;
    std::chrono::steady_clock::time_point last_present{};
    std::optional<RobotStateMessage> state;
    std::optional<RobotPose> pose;
    std::chrono::steady_clock::time_point pose_at{};
  };
  FleetView(DataPlane& plane, const InformationTypeRegistry& types, std::string id);
  void poll_loop();
  void ask_poses(const Query& query);
  void note_pose(const Sample& sample);

  DataPlane& plane_;
  QueryService queries_;
  std::mutex mutex_;
  std::map<std::string, Robot> robots_;
  struct Box {
    BoxPose pose;
    std::chrono::steady_clock::time_point at{};
  };
  std::map<std::string, Box> boxes_;
  std::map<std::string, std::shared_ptr<Connection>> pose_feeds_;  // by producer topic
  std::atomic<bool> stop_{false};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::thread poller_;
};

}  // namespace comutar
