#include "dds/secure_participant.hpp"

#include <mutex>
#include <set>

#include <spdlog/spdlog.h>

#include "dds/presence_book.hpp"
#include "security/pki.hpp"

namespace comutar::dds {
namespace {

// A peer that does not authenticate is invisible otherwise: say so, once per peer.
class AuthenticationLog final : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit AuthenticationLog(std::string me) : me_(std::move(me)) {}
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    ParticipantKey key{};
    std::copy(std::begin(info.guid.guidPrefix.value), std::end(info.guid.guidPrefix.value), key.begin());
    const std::string peer = peer_id(key);
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
      failed_.erase(peer);
      return;
    }
    if (!failed_.insert(peer).second) return;
    spdlog::warn("[{}] DDS Security: participant {} did not authenticate (no certificate of this fleet's CA, "
                 "or its permissions refused it); it stays unheard", me_, peer);
  }

 private:
  std::string me_;
  std::mutex mutex_;
  std::set<std::string> failed_;
};

}  // namespace

Result<Security> secure(const DataPlaneOptions& options, eprosima::fastdds::dds::DomainParticipantQos& pqos) {
  Security s;
  if (options.security.empty()) return s;
  COMUTAR_ASSIGN_OR_RETURN(s.identity, security::load_identity(options.security));
  for (const auto& [name, value] : s.identity->dds_properties()) {
    pqos.properties().properties().emplace_back(name, value);
  }
  const security::Identity id = *s.identity;
  s.access.granted = [id](const std::string& topic) { return id.may_publish(topic); };
  s.access.who = "participant '" + id.name + "' (role " + security::role_name(id.role) + ", " + id.dir.string() + ")";
  s.certifier = [names = std::make_shared<security::CertifiedNames>()](const std::string& name, const PeerId& peer) {
    return names->certifies(peer, name);
  };
  s.listener = std::make_shared<AuthenticationLog>(id.name);
  return s;
}

std::string Security::describe() const {
  if (!identity) return {};
  return ", DDS Security as '" + identity->name + "' (" + security::role_name(identity->role) + ", " + identity->dir.string() + ")";
}

}  // namespace comutar::dds
