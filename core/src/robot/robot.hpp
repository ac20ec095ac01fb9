// A robot composed from its manifest: its resources (a ledger), its action instances created
// from plugins and configured, and the admission, lifecycle and stepping of those actions.
// Admitting an action admits the local producers its inputs need (Alg. 1's first test over
// the whole chain); cross-robot connections arrive with queries and the auction.
#pragma once

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "plugin/catalog.hpp"
#include "feasibility/position_feasibility.hpp"
#include "manifest/manifest.hpp"
#include "model/names.hpp"
#include "model/resource_ledger.hpp"

namespace comutar {

// Finds where the demands on a resource outside the asking robot go (another robot, or l = 0):
// its ledger in this process, or a proxy to its owner's process. Null when nobody owns it.
class ResourceDirectory {
 public:
  virtual ~ResourceDirectory() = default;
  virtual DemandTarget* ledger_of_robot(std::string_view robot_id) = 0;
  virtual DemandTarget* environment_ledger() = 0;
};

enum class ActionState { kIdle, kAdmitted, kActive, kFailed };

// An input fed from outside the robot: another robot's action output, in process (the embedded
// runtime) or through a data-plane connection (a query's answer). Wired by whoever formed the
// coalition; an input with a feed needs no producer on this robot.
class InputFeed {
 public:
  virtual ~InputFeed() = default;
  virtual std::optional<Sample> latest() const = 0;
  virtual std::string describe() const = 0;  // e.g. "right/export_box/data"
};

// Motion control: every tick the robot samples its dynamic window, keeps the candidates inside
// the ∩ of its position constraints (its ledger's "position" resource) and clear of the map's
// obstacles, and drives the one its active actions score best.
struct MotionSettings {
  double footprint_radius = 0.2;
  double safety_margin = 0.05;  // m added to the footprint in collision checks
  KinematicLimits limits;
  DynamicWindowOptions window;
  std::vector<ObstacleShape> map;  // obstacles the robot knows of (a map); detected ones come as constraints
  double report_still_after = 3.0;  // s without moving, while an action asks to, before it is logged
};

struct MotionReport {
  Time t = 0;
  double v = 0, w = 0;  // the command sent
  // The dynamic window this tick (paper Fig. 8: the position resource available until the next
  // tick): candidates sampled, left out by the region, by obstacles, by velocity-space
  // constraints, and admissible.
  std::size_t sampled = 0, outside = 0, blocked = 0, refused = 0, admissible = 0;
  std::vector<std::string> stalled;  // actions left out this tick to resolve a conflict
  std::string stopped_because;       // non-empty when the robot was told to stop
  // While an active action asks for motion and the robot stays within 0.1 m of one spot: for how
  // long, and (from MotionSettings::report_still_after on) why: no admissible candidate, or none
  // that gets it anywhere. 0 and empty while it moves.
  double still_for = 0.0;
  std::string still_because;
};
const char* to_string(ActionState state) noexcept;

class Robot {
 public:
  // Creates and configures every action instance; every problem is reported at once.
  static Result<std::unique_ptr<Robot>> compose(const RobotManifest& manifest, const Catalog& catalog,
                                                ResourceDirectory& directory, Devices devices = {});
  ~Robot();
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  const std::string& id() const { return manifest_.id; }
  const RobotManifest& manifest() const { return manifest_; }
  ResourceLedger& ledger() { return ledger_; }
  const ResourceLedger& ledger() const { return ledger_; }
  void set_devices(Devices devices) { devices_ = devices; }

  std::vector<std::string> instances() const;
  Result<ActionState> state(std::string_view instance) const;
  std::string last_error(std::string_view instance) const;
  const ActionManifest* manifest_of(std::string_view instance) const;
  // The action's own progress estimate in [0, 1] (0 for an unknown instance or a throwing action).
  double progress(std::string_view instance) const;

  // Could `instance`, with the producers its inputs need, be admitted now? Changes nothing.
  Admission can_admit(std::string_view instance, Time t);
  // Reserves the chain's resources on every ledger it touches, or nothing (kResourceExceeded).
  Result<Admission> admit(std::string_view instance, Time t);
  // Admits if needed, then activates producers before consumers; rolls back on failure.
  Status activate(std::string_view instance, Time t);
  // Deactivates and releases `instance`, and any producer no other admitted action needs.
  Status release(std::string_view instance, Time t);
  // One control tick: steps active actions, producers first. An action whose step throws or
  // fails is deactivated and released, and its error recorded; the others keep running.
  void step(Time t);
  // Holds `instances` still (or lets them go on): a held instance keeps what it reserved and
  // stays active but is not stepped, and while any is held the robot does not move (its drive
  // is commanded to a stop every control period). A task whose supervisor cannot hear the robot
  // is held so (docs/auction.md, fencing); releasing an instance ends its hold.
  void hold_still(const std::vector<std::string>& instances, bool held);
  bool holds_still() const;

  std::optional<Sample> latest(std::string_view instance, std::string_view port) const;
  // What is left of `task` if the instance gives it up (Action::remaining); the task's own
  // parameters when the action throws.
  Parameters remaining(std::string_view instance, const TaskSpec& task) const;
  // The newest stamp among the instance's outputs, and since when it is active.
  std::optional<Time> last_output(std::string_view instance) const;
  std::optional<Time> active_since(std::string_view instance) const;
  // An active producer that has output nothing for longer than `stale_after` is declared failed
  // (a halted sensor); returns why, or nullopt when it is fine (or produces nothing by design).
  // One that has output nothing yet since it was activated has `first_output` (if longer): a
  // feed from another robot needs discovery first, which packet loss stretches to seconds.
  std::optional<std::string> fail_if_silent(std::string_view instance, Time t, double stale_after,
                                            double first_output = 0.0);
  // Declares an instance failed (a producer that stopped): it is deactivated and released, and
  // stays out of every chain and bid until the robot is recomposed.
  Status fail(std::string_view instance, const std::string& reason, Time t);
  // A failed instance whose cause has gone (its device is back) is idle again, and may be admitted
  // into chains and bids; an error for an instance that is not failed.
  Status recover(std::string_view instance);

  // Re-creates and configures an idle instance with the robot manifest's parameters overridden
  // by a task's (only parameters the action declares; each checked against its spec). The
  // instance keeps its old configuration when that fails.
  Status configure_for_task(std::string_view instance, const TaskSpec& task);
  // The instance's cost for `task` (Action::cost_estimate); an error when it is not finite and
  // non-negative, or the action throws.
  Result<double> cost_estimate(std::string_view instance, const TaskSpec& task) const;
  // Runs once (activate, step, deactivate) each producer of the admitted instance's chain that is
  // not active, so that the chain's cost estimates read what it would produce now (where the
  // robot is) rather than nothing, or a sample from the last time it ran. A producer that cannot
  // run is skipped (its consumers estimate without it); nothing it does counts as a failure.
  void preview_chain(std::string_view instance, Time t);
  // Inputs along the instance's chain that nothing on this robot can produce and no feed
  // serves: (instance, port, information type). Empty when the chain is complete; otherwise
  // the alternative sets of inputs to feed from other robots, in the order to try them (through
  // each local candidate producer first, then the input itself). A consumer that declares a text
  // parameter "from_action" takes that input only from instances of that action (import_data
  // takes map-frame data from export_data only); the auction feeds a framework type with a pose
  // in it from another robot only into such an input (AuctionParticipant, docs/plugin-guide.md).
  struct MissingInput {
    std::string instance, port, type;
    std::string producer_action;  // the consumer's "from_action" parameter, when it declares one
  };
  std::vector<std::vector<MissingInput>> missing_inputs(std::string_view instance) const;
  // The information type a port of the instance carries (a * port: its "type" parameter).
  std::string port_type(std::string_view instance, const Port& port) const;
  // The local producers `instance` would use now (its chain, itself included, producers first).
  std::vector<std::string> chain_of(std::string_view instance) const;

  // What feeds each input of `instance` now: a producer on this robot or a feed from another,
  // both as "<robot>/<instance>/<port>" (a feed as it describes itself); inputs fed by nothing
  // are left out.
  struct InputLink {
    std::string port, source;
  };
  std::vector<InputLink> input_links(std::string_view instance) const;

  // Feeds an input of `instance` from outside the robot (replacing any earlier feed); the
  // input's type must match the feed's samples, which Context::input checks as they arrive.
  Status connect_feed(std::string_view instance, std::string_view port, std::shared_ptr<InputFeed> feed);
  void disconnect_feed(std::string_view instance, std::string_view port);

  // Turns on motion control in step(); the robot needs a drive device and a robot-pose producer.
  void enable_motion(MotionSettings settings);
  const MotionReport& last_motion() const { return last_motion_; }
  const MotionSettings& motion_settings() const { return motion_; }
  // Every (time, instance) at which an action began to be stalled by a position conflict.
  const std::vector<std::pair<Time, std::string>>& stall_log() const { return stall_log_; }

  // Deactivates everything and releases every reservation, here and on other robots. Called by
  // the destructor; a runtime hosting several robots calls it on all of them before destroying
  // any, since a robot's demands may sit in a teammate's ledger.
  void shutdown(Time t);

 private:
  struct Instance;
  class Context;
  struct Plan;
  class MotionArbiter;  // one control tick's conflict resolution (robot_motion.cpp)

  Robot(RobotManifest manifest, ResourceDirectory& directory, Devices devices);
  bool resolvable(const Instance& inst, std::set<std::string>& visiting) const;
  std::vector<std::vector<MissingInput>> gap_options(const Instance& inst, std::set<std::string>& visiting) const;
  Instance* find(std::string_view name);
  const Instance* find(std::string_view name) const;
  Status plan_chain(Instance& inst, Plan& plan, std::set<std::string>& visiting, Time t);
  Status build_plan(std::string_view instance, Plan& plan, Time t);
  bool admissible(const Plan& plan, Time t);
  Result<std::map<DemandTarget*, std::vector<Demand>>> demands_of(const Plan& plan, Time t);
  Status check_declared_returned(const Instance& inst, const std::vector<ConstraintFunction>& phis) const;
  void free_instance(Instance& inst, Time t);
  std::vector<Instance*> producers_first(const std::vector<Instance*>& roots);
  std::vector<Instance*> activation_order();
  void control(Time t);
  void track_stillness(MotionReport& report, bool asks, const Pose2D& at);
  std::optional<RobotPose> pose_estimate() const;
  bool any_active_needs_pose() const;  // an active action takes robot-pose or asks for motion  // the newest robot-pose an active action produced

  RobotManifest manifest_;
  const Catalog* catalog_ = nullptr;
  ResourceDirectory& directory_;
  Devices devices_;
  ResourceLedger ledger_;
  Time now_ = 0.0;  // the time of the call in progress, what contexts report as now()
  std::vector<std::unique_ptr<Instance>> instances_;
  std::uint64_t admissions_ = 0;  // admission counter: later admitted, lower priority in a conflict
  std::unique_ptr<PositionFeasibility> feasibility_;
  MotionSettings motion_;
  MotionReport last_motion_;
  std::set<std::string> stalled_;
  std::vector<std::pair<Time, std::string>> stall_log_;
  std::optional<Time> still_since_;  // since when it has stayed near still_at_ while asked to move
  Pose2D still_at_;           // where it was at still_anchored_
  Time still_anchored_ = 0.0;  // when still_at_ was taken: creeping 0.1 m slower than report_still_after re-anchors
  bool still_reported_ = false;
};

// A scenario script's step applied to its robot: what the ledgers said and whether it happened.
struct ScriptEvent {
  ScriptStep step;
  bool ok = false;
  Admission admission;  // what the ledgers said
  std::string error;    // why the step failed, when it did
};
// Admits, activates or releases `step.action` on `robot` at `step.at`; an admission or
// activation is tried only when the ledgers admit it (the event says which refused).
ScriptEvent apply_script_step(Robot& robot, const ScriptStep& step);
// The log line of an applied step, the same in every mode:
// "t=15.0 activate r1/survey: ok", or "...: refused (why)".
std::string describe(const ScriptEvent& event);

}  // namespace comutar
