// What each robot says of itself twice a second, on rt/comutar/robot_states
// (idl/comutar/msg/Framework.idl, RobotState): its actions' states and its resources' loads with
// the demands that make them up. Read by dashboards and tools (`comutar dispatcher --http`);
// the auction never reads it, so a robot that does not publish it is allocated as well.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "comutar/resource.hpp"
#include "comutar/result.hpp"
#include "dataplane/data_plane.hpp"

namespace comutar {

inline constexpr const char* kRobotStatesTopic = "rt/comutar/robot_states";

struct RobotStateMessage {
  struct Input {
    std::string port, source;  // source: "<robot>/<instance>/<port>" of what feeds it
  };
  struct Action {
    std::string instance, state;  // idle, active, stalled (active, left out of motion this tick), failed
    std::vector<Input> inputs;
  };
  struct Resource {
    std::string name, kind;
    std::optional<double> capacity;      // a scalar kind's
    std::optional<ResourceValue> load;   // nullopt for a plugin-defined kind (see `text`)
    std::string text;                    // the load as its kind describes it
    std::vector<DemandMessage::Value> holds;  // each demand on it that has a wire form
  };
  std::string robot_id;
  double mission_time = 0.0;
  std::vector<Action> actions;
  std::vector<Resource> resources;
  std::uint32_t sampled = 0, outside = 0, blocked = 0, refused = 0, admissible = 0;  // Fig. 8's window
  std::string stopped_because;
  double footprint_radius = 0.0;  // m, what the map draws
};

// The topic in one participant. The writer is created on the first `publish`, the reader on the
// first `on_state`: robots do not read each other's states.
class RobotStateTopic {
 public:
  virtual ~RobotStateTopic() = default;
  virtual Status publish(const RobotStateMessage& state) = 0;
  // Called on a DDS thread with each state heard from the participant whose presence holds its
  // robot's id (another participant's is dropped); must not block. An empty callback unsets.
  virtual Status on_state(std::function<void(const RobotStateMessage&)> callback) = 0;
};

}  // namespace comutar
