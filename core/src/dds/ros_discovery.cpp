#include "dds/ros_discovery.hpp"

#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string_view>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "rmw_dds_common/msg/ParticipantEntitiesInfoHumblePubSubTypes.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"

namespace comutar::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::GUID_t;
using eprosima::fastrtps::types::ReturnCode_t;

// A GUID as rmw copies it into a Gid: the 12-byte prefix, then the 4-byte entity id, then zeros.
template <class Gid>
Gid gid_of(const GUID_t& guid) {
  Gid g;
  auto& data = g.data();
  data.fill(0);
  std::memcpy(data.data(), guid.guidPrefix.value, 12);
  std::memcpy(data.data() + 12, guid.entityId.value, 4);
  return g;
}

// The wire type of ros_discovery_info, in its Iron-on layout (Info = rmw_dds_common::msg::...)
// or its Humble one (rmw_dds_common_humble::msg::..., renamed to the same wire name).
template <class Info, class Node, class Gid, class PubSub>
class Discovery final : public RosDiscovery {
 public:
  Discovery(fdds::DomainParticipant* p, fdds::Publisher* pub, fdds::Subscriber* sub, std::string name, std::string ns)
      : participant_(p), publisher_(pub), subscriber_(sub), name_(std::move(name)), ns_(std::move(ns)) {}
  ~Discovery() override {
    if (writer_ != nullptr) publisher_->delete_datawriter(writer_);
    if (topic_ != nullptr) participant_->delete_topic(topic_);
  }

  Status open(const HostedRosNodes& hosted) {
    auto* type = new PubSub();
    type->setName("rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
    type->auto_fill_type_information(false);
    type->auto_fill_type_object(false);
    support_ = fdds::TypeSupport(type);
    if (support_.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      return Error(ErrorCode::kInternal, "cannot register ros_discovery_info's type");
    }
    topic_ = participant_->create_topic(kRosDiscoveryTopic, support_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic_ == nullptr) return Error(ErrorCode::kInternal, "cannot create the topic ros_discovery_info");
    // As rmw publishes it: reliable, transient local, keep last 1.
    fdds::DataWriterQos q = publisher_->get_default_datawriter_qos();
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
    writer_ = publisher_->create_datawriter(topic_, q);
    if (writer_ == nullptr) return Error(ErrorCode::kInternal, "cannot create a writer on ros_discovery_info");
    return refresh(hosted);
  }

  Status refresh(const HostedRosNodes& hosted) override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Node> nodes(1 + hosted.nodes.size());
    nodes[0].node_namespace(ns_);
    nodes[0].node_name(name_);
    std::map<std::string, std::size_t> index;  // robot id: its node
    for (const auto& [robot, n] : hosted.nodes) {
      const std::size_t i = index.size() + 1;
      index[robot] = i;
      nodes[i].node_namespace(n.ns);
      nodes[i].node_name(n.name);
    }
    auto node_of = [&](const GUID_t& guid) -> Node& {
      auto owner = hosted.owner.find(guid);
      if (owner == hosted.owner.end()) return nodes[0];
      auto i = index.find(owner->second);
      return i == index.end() ? nodes[0] : nodes[i->second];
    };
    std::vector<fdds::DataWriter*> writers;
    publisher_->get_datawriters(writers);
    for (fdds::DataWriter* w : writers) {
      if (w != writer_) node_of(w->guid()).writer_gid_seq().push_back(gid_of<Gid>(w->guid()));
    }
    std::vector<fdds::DataReader*> readers;
    subscriber_->get_datareaders(readers);
    for (fdds::DataReader* r : readers) node_of(r->guid()).reader_gid_seq().push_back(gid_of<Gid>(r->guid()));
    Info info;
    info.gid(gid_of<Gid>(participant_->guid()));
    for (Node& n : nodes) info.node_entities_info_seq().push_back(std::move(n));
    if (!writer_->write(&info)) {
      return Error(ErrorCode::kInternal, "cannot write ros_discovery_info");
    }
    return {};
  }

 private:
  fdds::DomainParticipant* participant_;
  fdds::Publisher* publisher_;
  fdds::Subscriber* subscriber_;
  std::string name_, ns_;
  std::mutex mutex_;
  fdds::TypeSupport support_;
  fdds::Topic* topic_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
};

}  // namespace

bool ros_distro_has_long_gids() {
  const char* distro = std::getenv("ROS_DISTRO");
  if (distro == nullptr) return false;
  const std::string_view d(distro);
  return d == "humble" || d == "galactic" || d == "foxy";
}

Result<std::unique_ptr<RosDiscovery>> make_ros_discovery(fdds::DomainParticipant* participant, fdds::Publisher* publisher,
                                                         fdds::Subscriber* subscriber, const std::string& name,
                                                         const std::string& ns, const HostedRosNodes& hosted) {
  namespace now = rmw_dds_common::msg;
  namespace old = rmw_dds_common_humble::msg;
  if (ros_distro_has_long_gids()) {
    auto d = std::make_unique<Discovery<old::ParticipantEntitiesInfo, old::NodeEntitiesInfo, old::Gid,
                                        old::ParticipantEntitiesInfoPubSubType>>(participant, publisher, subscriber, name, ns);
    COMUTAR_RETURN_IF_ERROR(d->open(hosted));
    return std::unique_ptr<RosDiscovery>(std::move(d));
  }
  auto d = std::make_unique<Discovery<now::ParticipantEntitiesInfo, now::NodeEntitiesInfo, now::Gid,
                                      now::ParticipantEntitiesInfoPubSubType>>(participant, publisher, subscriber, name, ns);
  COMUTAR_RETURN_IF_ERROR(d->open(hosted));
  return std::unique_ptr<RosDiscovery>(std::move(d));
}

}  // namespace comutar::dds
