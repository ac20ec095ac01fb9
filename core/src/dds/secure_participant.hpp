// DDS Security on a participant (docs/security.md): the identity folder of DataPlaneOptions::
// security loaded and checked, its plugins' properties set in the participant's QoS, what it
// may write, and the names its peers' certificates bind.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "comutar/result.hpp"
#include "dataplane/data_plane.hpp"
#include "dataplane/provenance.hpp"
#include "dds/channel.hpp"
#include "security/identity.hpp"

namespace comutar::dds {

struct Security {
  std::optional<security::Identity> identity;  // none: security off
  WriteAccess access;                          // every topic when off
  Provenance::Certifier certifier;             // empty when off
  // Logs each peer that failed authentication, once (the participant's listener; none when off).
  std::shared_ptr<eprosima::fastdds::dds::DomainParticipantListener> listener;
  // ", DDS Security as 'r1' (robot, /etc/comutar/r1)", or "".
  std::string describe() const;
};

// Security off when `options.security` is empty; else the identity there (an error says what
// is wrong with it), set in `pqos`.
Result<Security> secure(const DataPlaneOptions& options, eprosima::fastdds::dds::DomainParticipantQos& pqos);

}  // namespace comutar::dds
