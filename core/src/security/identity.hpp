// A participant's identity folder (issued by `comutar security init`: security/pki.hpp), loaded
// and checked before a participant uses it: every file there, the certificate signed by the CA
// beside it, in its validity, and issued to the name the folder says.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "comutar/result.hpp"
#include "security/roles.hpp"

namespace comutar::security {

struct Identity {
  std::filesystem::path dir;  // absolute
  std::string name;
  Role role = Role::kRobot;
  std::string ros_namespace;  // a robot's body's namespace, when it is not /<name> (identity.json "namespace")
  bool revocations = false;  // dir/crl.pem: the fleet's revocation list, checked at every authentication
  // The DDS Security plugins' properties (dds.sec.*): authentication with this certificate,
  // access control with the signed governance and permissions, AES-GCM-GMAC cryptography.
  std::map<std::string, std::string> dds_properties() const;
  bool may_publish(const std::string& topic) const { return security::may_publish(role, name, topic, ros_namespace); }
};

// The identity in `dir` (DIR/NAME of `comutar security init`). Errors name the file and say
// what is wrong ("…/r1/cert.pem: not signed by …/r1/ca.pem", "…: expired on …", "…: revoked").
Result<Identity> load_identity(const std::filesystem::path& dir);

// The environment variable a command's --security defaults to.
inline constexpr const char* kSecurityEnv = "COMUTAR_SECURITY";

}  // namespace comutar::security
