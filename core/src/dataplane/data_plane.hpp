// The data plane: sensor-database samples and framework messages on DDS topics, robot presence,
// and the liveliness of producers. This interface knows nothing of Fast DDS; its implementation
// (core/src/dds/) is the only code that does.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "comutar/action.hpp"
#include "comutar/information_type.hpp"
#include "comutar/resource.hpp"
#include "comutar/result.hpp"
#include "dataplane/auction_messages.hpp"
#include "dataplane/clock_topic.hpp"
#include "dataplane/connection_qos.hpp"
#include "dataplane/task_messages.hpp"

namespace comutar {

struct DataPlaneOptions {
  int domain_id = 0;
  std::string participant_name = "comutar";
  // Fast DDS XML profiles to load before anything is created (QoS overrides by profile name);
  // unset: $FASTRTPS_DEFAULT_PROFILES_FILE, if set. A file that is missing or does not parse is
  // an error. A default participant profile's name and lease win over participant_name and
  // liveliness_lease when it sets them.
  std::optional<std::string> profiles_file;
  // kDefault: Fast DDS's built-in transports (UDPv4, and shared memory between processes of one
  // host) unless a loaded profile says otherwise. kUdp: UDPv4 only, every interface (what a loss
  // test or a firewall sees; shared memory would bypass both). kUdpLoopback: UDPv4 on 127.0.0.1
  // only. kSharedMemory: one host only.
  enum class Transport { kDefault, kUdp, kUdpLoopback, kSharedMemory } transport = Transport::kDefault;
  double liveliness_lease = 2.0;  // s; a writer silent (dead process) for longer is "not alive"
  // When set, this participant's readers of the auction's addressed topics (bids, start reports,
  // offers, releases) take only messages for this id (a content filter the writers apply): a
  // robot does not receive the bids sent to others.
  std::string auction_recipient;
  // A participant that hosts robots (host(), `comutar fleet`): its readers of the addressed
  // topics take only what is for everyone or for one of the robots it hosts (the same filter, over
  // their set), so the bids its robots send an auctioneer elsewhere are not delivered back to it.
  // Not with auction_recipient.
  bool hosting = false;
  // An identity folder of `comutar security init` (DIR/NAME): DDS Security on, with that
  // certificate and its role's permissions (docs/security.md). Empty: off.
  std::string security;
};

// The command-line names of the transports ("default", "udp", "udp-loopback", "shm") and back;
// an unknown name is an error that lists the known ones.
const char* transport_name(DataPlaneOptions::Transport transport);
Result<DataPlaneOptions::Transport> parse_transport(const std::string& name);

// ROS 2 conventions: topics "rt/<namespace>/<name>", types "comutar::msg::dds_::Name_".
std::string output_topic(const std::string& robot, const std::string& instance, const std::string& port);
inline constexpr const char* kRobotsTopic = "rt/comutar/robots";
inline constexpr const char* kQueriesTopic = "rt/comutar/queries";
inline constexpr const char* kQueryAnswersTopic = "rt/comutar/query_answers";
inline constexpr const char* kDemandsTopic = "rt/comutar/demands";

class SampleWriter {
 public:
  virtual ~SampleWriter() = default;
  virtual Status write(const Sample& sample) = 0;
  virtual std::size_t matched_readers() const = 0;
  virtual const std::string& topic() const = 0;
};

struct ReaderEvents {
  std::function<void(const Sample&)> on_sample;
  std::function<void()> on_deadline_missed;          // the producer fell silent (DEADLINE)
  std::function<void(int alive_writers)> on_liveliness;  // a writer's process came or went
  std::function<void(int matched_writers)> on_matched;
  std::function<void(const std::string&)> on_error;  // a sample that could not be decoded, an incompatible QoS
};

class SampleReader {
 public:
  virtual ~SampleReader() = default;
  virtual std::size_t matched_writers() const = 0;
  virtual const std::string& topic() const = 0;
};

// A robot as the domain sees it (the RobotAnnouncement message).
struct RobotPresence {
  struct ActionInfo {
    std::string instance, action;
    std::vector<std::string> output_types, tasks;
    std::vector<ParamSpec> task_params;  // what a task may set (name, type, range), when it accomplishes any
  };
  struct ResourceInfo {
    std::string name, kind;
    std::optional<double> capacity;
  };
  std::string robot_id;
  std::vector<ActionInfo> actions;
  std::vector<ResourceInfo> resources;
  std::string version;  // the comutar release the robot runs
};

enum class PresenceChange { kJoined, kLeft };

// A robot id announced by two live participants (named by their GUID prefixes): the second
// is refused while the first holds it (dataplane/provenance.hpp).
struct PresenceConflict {
  std::string robot, holder, refused;
};

// A query broadcast on rt/comutar/queries.
struct QueryRequestMessage {
  std::string query_id;  // "<consumer>/<n>"
  std::string consumer;
  std::string query;     // the paper's notation
  double deadline = 0;   // s after sending by which answers count
};

// A producer's answer on rt/comutar/query_answers.
struct QueryAnswerMessage {
  std::string query_id;
  std::string producer;
  std::string instance;
  std::string topic;
  std::string type_name;
  bool accepted = false;
  std::string reason;
  double rate_hz = 0;
  double cost = 0;
};

// What a demand message asks or says (idl/comutar/msg/Framework.idl: who sends each).
enum class DemandKind { kCheck, kReserve, kReply, kUpdate, kRelease, kRevoke };
inline const char* to_string(DemandKind kind) {
  static constexpr std::array<const char*, 6> kNames{"check", "reserve", "reply", "update", "release", "revoke"};
  return kNames[static_cast<std::size_t>(kind)];
}

// Demands on another robot's resources, on rt/comutar/demands (idl/comutar/msg/Framework.idl says what each
// kind carries). Values are scalars or regions; a plugin-defined value cannot travel.
struct DemandMessage {
  struct Value {
    std::string holder, resource, kind;
    ResourceValue value;
  };
  DemandKind kind = DemandKind::kCheck;
  std::string request_id, sender, owner, holder;
  std::vector<Value> demands;
  bool admitted = false;
  std::vector<std::string> refusals, explanations;
  std::string reason;
};

class RobotStateTopic;

class DataPlane {
 public:
  virtual ~DataPlane() = default;
  // One DDS participant. Fails with a clear error if the domain id, profile file or transport is unusable.
  static Result<std::unique_ptr<DataPlane>> create(const DataPlaneOptions& options, const InformationTypeRegistry& types);

  virtual Result<std::unique_ptr<SampleWriter>> create_writer(const std::string& topic, const std::string& type_name,
                                                              const ConnectionQos& qos) = 0;
  virtual Result<std::unique_ptr<SampleReader>> create_reader(const std::string& topic, const std::string& type_name,
                                                              const ConnectionQos& qos, ReaderEvents events) = 0;

  // Announces this participant's robot (TRANSIENT_LOCAL: late joiners see it) and keeps it alive.
  virtual Status announce(const RobotPresence& robot) = 0;
  // Robots joining (announced) and leaving (liveliness lost or participant removed). Robots
  // already known when the callback is set are reported as joining at once.
  virtual void on_presence(std::function<void(PresenceChange, const RobotPresence&)> callback) = 0;
  virtual std::vector<RobotPresence> robots() const = 0;
  virtual std::vector<PresenceConflict> presence_conflicts() const { return {}; }

  // Every on_*() setter returns once the callback it replaces (or clears) is running on no other
  // thread, and none starts after: an object that clears its callbacks first may then go.
  //
  // The query protocol's two topics (RELIABLE, VOLATILE). Callbacks run on DDS threads.
  virtual Status send_query(const QueryRequestMessage& request) = 0;
  virtual Status send_answer(const QueryAnswerMessage& answer) = 0;
  virtual void on_query(std::function<void(const QueryRequestMessage&)> callback) = 0;
  virtual void on_answer(std::function<void(const QueryAnswerMessage&)> callback) = 0;

  // The auction's topics (RELIABLE, VOLATILE), one per message role (dataplane/auction_messages.hpp).
  // Every participant receives every message it may read, its own included (synchronously, on
  // the writing thread): the callback must not block.
  virtual Status send_auction(const AuctionMessage& message) = 0;
  virtual void on_auction(std::function<void(const AuctionMessage&)> callback) = 0;
  // Readers matched with this participant's writer on `topic`, its own included. A participant
  // seen on the presence topic may not be matched here yet: what is sent to it now is lost.
  virtual std::size_t auction_readers(AuctionTopic topic) const = 0;
  // Writers matched with this participant's reader of `topic`, counting this participant as
  // one whether or not it writes there (under DDS Security it may not): a peer's
  // answers on that topic reach us once it is matched here.
  virtual std::size_t auction_writers(AuctionTopic topic) const = 0;
  // Whether the participant that announced robot `robot_id` is matched with this one both ways
  // on every auction topic. Each topic is discovered on its own: under packet loss a robot can
  // be present for seconds before its bids or reports reach us (a lost discovery message is
  // repaired after a second).
  virtual bool auction_matched(const std::string& robot_id) const = 0;
  // How many participants announced `robots` (one per robot, unless some share one: host()).
  virtual std::size_t participants_of(const std::set<std::string>& robots) const { return robots.size(); }
  // Waits up to `seconds` until every reader acknowledged what this participant wrote on
  // `topic` (a robot's last report before its participant goes); false when some did not.
  virtual bool flush_auction(AuctionTopic topic, double seconds) const = 0;

  // The coordination topic (RELIABLE, VOLATILE), delivered like the auction's. Fails when a
  // value is plugin-defined (it has no wire form).
  virtual Status send_demand(const DemandMessage& message) = 0;
  virtual void on_demand(std::function<void(const DemandMessage&)> callback) = 0;

  // The task service's topics (idl/comutar/msg/Dispatch.idl), created on first use: robots never pay for them.
  virtual Result<TaskTopics*> tasks() = 0;
  // The simulated clock (rt/clock), created on first use.
  virtual Result<ClockTopic*> clock() = 0;
  // Robots' states (dataplane/robot_state.hpp), created on first use.
  virtual Result<RobotStateTopic*> robot_states() = 0;
  // This participant as a ROS 2 node, `name` in `ns` ("/" or "/fleet"), on ros_discovery_info
  // (docs/ros2.md): `ros2 node list` shows it. Its readers and writers are published again as
  // they are created.
  virtual Status advertise_ros_node(const std::string& name, const std::string& ns) = 0;

  // What the participant runs with, for logs: "participant 'r1' on domain 7, lease 20 s
  // (announced every 2 s), profiles from /etc/fleet.xml".
  virtual std::string describe() const { return {}; }
  // Leaves the domain now, from any thread, for a process about to end without stopping (a
  // plugin stuck in step()): peers see the participant go at once instead of after its lease.
  // Nothing of the plane may be used afterwards. It may block (a DDS callback waiting for the
  // stuck thread): call it with a deadline.
  virtual void leave_now() {}

  // Another robot on this participant (`comutar fleet`, docs/fleet.md): a plane with its own
  // presence (a writer of its own: it joins and leaves on its own) and its own callbacks, sharing
  // this participant's endpoints, topics and threads. An auction message addressed to one robot
  // reaches only that robot's callback. This plane must outlive it. Fails under DDS Security (a
  // certificate names one robot), when this plane's auction readers are filtered for one robot
  // (auction_recipient), and for an id hosted here already.
  virtual Result<std::unique_ptr<DataPlane>> host(const std::string& robot_id) {
    return Error(ErrorCode::kFailedPrecondition, "this data plane cannot host robot '" + robot_id + "'");
  }
};

}  // namespace comutar
