#include "dds/secure_participant.hpp"

#include "security/pki.hpp"

namespace comutar::dds {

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
  s.certifier = [](const std::string& name, const PeerId& peer) { return security::certifies(peer, name); };
  return s;
}

std::string Security::describe() const {
  if (!identity) return {};
  return ", DDS Security as '" + identity->name + "' (" + security::role_name(identity->role) + ", " + identity->dir.string() + ")";
}

}  // namespace comutar::dds
