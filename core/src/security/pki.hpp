// `comutar security init`: a certificate authority, one identity per participant and the signed
// DDS Security documents, with OpenSSL's libcrypto (docs/security.md, docs/decisions.md).
//
//   DIR/ca.pem, DIR/ca.key          the CA (the key stays here: keep DIR private)
//   DIR/governance.xml, .p7s        the domain's rules, signed by the CA
//   DIR/NAME/                        what participant NAME needs, and nothing of the others':
//     identity.json                  {"name", "role"}
//     cert.pem, key.pem              its certificate (subject CN=NAME,O=comutar) and private key
//     ca.pem, governance.p7s         copies, so the folder is all a machine needs
//     permissions.xml, .p7s          what its role may write, signed by the CA
//     crl.pem                        the fleet's revocations, once there are any
//   DIR/crl.pem                      certificates revoked (comutar security revoke), signed by the CA
//
// An existing CA is kept (so participants can be added or re-issued later); its key never
// leaves DIR.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "comutar/result.hpp"
#include "security/roles.hpp"

namespace comutar::security {

struct Participant {
  std::string name;
  Role role = Role::kRobot;
  std::string ros_namespace{};  // a robot's body's ROS 2 namespace when it is not /<name> ("/warehouse/bot7")
};

// "r1:robot" -> {r1, kRobot}; "r1:robot:/warehouse/bot7" -> the same, whose body's topics are in
// that namespace (comutar robot --namespace). The name must be a ROS 2 token (it is a robot id and
// a topic token), the role one of role_names(); only a robot has a namespace.
Result<Participant> parse_participant(const std::string& spec);

// A validity of `days` (--days of init and revoke): within [1, 36500], or an error saying so.
Status check_days(int days);

struct InitOptions {
  std::filesystem::path dir;
  std::vector<Participant> participants;
  int days = 365;  // validity of the certificates and permissions issued now
};

// Creates (or, for a CA already in `dir`, reuses) the CA, then issues each participant's
// folder, replacing one issued before. Errors name the file or the participant.
Status init_security(const InitOptions& options);

struct RevokeOptions {
  std::filesystem::path dir;        // of `comutar security init`
  std::vector<std::string> names;   // participants whose certificate is revoked now
  int days = 365;                   // until the list must be signed again (its next update)
};

// Adds the certificates of `names` (DIR/NAME/cert.pem) to the fleet's revocation list, DIR/crl.pem
// (those revoked before stay), signs it with the CA and copies it into every identity folder of
// DIR. A participant with the list refuses to authenticate a revoked certificate, and a revoked
// identity's own folder no longer loads. Issuing NAME again gives it a new certificate, not revoked.
// Returns the serial numbers revoked now (hex).
Result<std::vector<std::string>> revoke(const RevokeOptions& options);

// The subject of a participant's certificate, as DDS Security permissions write it
// ("CN=r1,O=comutar").
std::string subject_of(const std::string& name);

// The first six bytes of the GUID prefix of a participant authenticated with `name`'s
// certificate: DDS Security derives them from the SHA-256 of the certificate's subject, and the
// authentication handshake refuses a participant whose GUID does not match its certificate.
std::array<std::uint8_t, 6> certified_prefix(const std::string& name);
// Whether the GUID prefix `prefix` (12 bytes, as hex "010f..." or raw) is one a participant
// holding `name`'s certificate can have.
bool certifies(const std::string& prefix_hex, const std::string& name);

// certifies() with each name's prefix computed once (a SHA-256 per message otherwise, on DDS
// threads). Thread-safe; it forgets everything past kCachedNames names (made-up names cost a
// hash each, and no memory).
class CertifiedNames {
 public:
  static constexpr std::size_t kCachedNames = 10000;
  bool certifies(const std::string& prefix_hex, const std::string& name);

 private:
  std::mutex mutex_;
  std::map<std::string, std::array<std::uint8_t, 6>> prefixes_;
};

}  // namespace comutar::security
