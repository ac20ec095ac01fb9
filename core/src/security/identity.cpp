#include "security/identity.hpp"

#include <array>

#include "model/input_file.hpp"
#include "model/names.hpp"
#include "security/openssl_util.hpp"
#include "security/pki.hpp"

namespace comutar::security {
namespace fs = std::filesystem;
namespace {

constexpr std::array<const char*, 5> kFiles = {"cert.pem", "key.pem", "ca.pem", "governance.p7s", "permissions.p7s"};

// Whether the certificate's subject is the one `comutar security init` gives `name`.
bool issued_to(X509* cert, const std::string& name) {
  return certified_prefix_of(X509_get_subject_name(cert)) == certified_prefix(name);
}

std::string text_of(const ASN1_TIME* t) {
  return written([&](BIO* out) { ASN1_TIME_print(out, t); });
}

// The folder's revocation list: the CA's, still current, and not listing this certificate.
Status check_revocations(const Identity& id, X509* cert, X509* ca) {
  const fs::path file = id.dir / "crl.pem";
  COMUTAR_ASSIGN_OR_RETURN(const Crl crl, read_crl(file, ca));
  if (const ASN1_TIME* next = X509_CRL_get0_nextUpdate(crl.get()); next != nullptr && X509_cmp_current_time(next) <= 0) {
    return Error(ErrorCode::kInvalidArgument, file.string() + ": out of date since " + text_of(next) +
                                                  " (sign it again: comutar security revoke DIR NAME)");
  }
  X509_REVOKED* revoked = nullptr;
  if (X509_CRL_get0_by_cert(crl.get(), &revoked, cert) == 1) {
    return Error(ErrorCode::kFailedPrecondition, (id.dir / "cert.pem").string() + ": revoked on " +
                                                   text_of(X509_REVOKED_get0_revocationDate(revoked)) + " (" + file.string() +
                                                   "); issue '" + id.name + "' a new identity: comutar security init");
  }
  return {};
}

Status check_certificate(const Identity& id) {
  const fs::path cert_file = id.dir / "cert.pem", ca_file = id.dir / "ca.pem", key_file = id.dir / "key.pem";
  COMUTAR_ASSIGN_OR_RETURN(const Cert cert, read_cert(cert_file));
  COMUTAR_ASSIGN_OR_RETURN(const Cert ca, read_cert(ca_file));
  COMUTAR_ASSIGN_OR_RETURN(const Key key, read_key(key_file));
  if (X509_verify(cert.get(), X509_get0_pubkey(ca.get())) != 1) {
    return Error(ErrorCode::kInvalidArgument, cert_file.string() + ": not signed by " + ca_file.string());
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    return Error(ErrorCode::kInvalidArgument, key_file.string() + ": not the key of " + cert_file.string());
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0) {
    return Error(ErrorCode::kInvalidArgument, cert_file.string() + ": expired on " + text_of(X509_get0_notAfter(cert.get())) +
                                                  " (issue it again: comutar security init)");
  }
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) > 0) {
    return Error(ErrorCode::kInvalidArgument, cert_file.string() + ": not valid before " + text_of(X509_get0_notBefore(cert.get())));
  }
  if (!issued_to(cert.get(), id.name)) {
    return Error(ErrorCode::kInvalidArgument, cert_file.string() + ": not issued to '" + id.name + "' (" + subject_of(id.name) + ")");
  }
  if (id.revocations) COMUTAR_RETURN_IF_ERROR(check_revocations(id, cert.get(), ca.get()));
  return {};
}

}  // namespace

Result<Identity> load_identity(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return Error(ErrorCode::kNotFound, dir.string() + ": no such identity folder (make one with: comutar security init DIR "
                                                      "--participant NAME:ROLE; then use DIR/NAME)");
  }
  Identity id;
  id.dir = fs::absolute(dir, ec).lexically_normal();
  COMUTAR_ASSIGN_OR_RETURN(const std::string text, read_input_file(id.dir / "identity.json", 1u << 16));
  COMUTAR_ASSIGN_OR_RETURN(const nlohmann::json j, parse_json_input(text));
  if (!j.is_object() || !j.contains("name") || !j["name"].is_string() || !j.contains("role") || !j["role"].is_string()) {
    return Error(ErrorCode::kInvalidArgument, (id.dir / "identity.json").string() + ": expected {\"name\": ..., \"role\": ...}");
  }
  id.name = j["name"].get<std::string>();
  auto role = parse_role(j["role"].get<std::string>());
  if (!role) return Error(ErrorCode::kInvalidArgument, (id.dir / "identity.json").string() + ": " + role.error().message());
  id.role = *role;
  if (j.contains("namespace")) {
    if (!j["namespace"].is_string() || !check_ros2_namespace(j["namespace"].get<std::string>())) {
      return Error(ErrorCode::kInvalidArgument, (id.dir / "identity.json").string() + ": \"namespace\" is not a ROS 2 namespace");
    }
    id.ros_namespace = j["namespace"].get<std::string>();
  }
  for (const char* f : kFiles) {
    if (!fs::is_regular_file(id.dir / f, ec)) {
      return Error(ErrorCode::kNotFound, (id.dir / f).string() + ": missing (issue the identity again: comutar security init)");
    }
  }
  id.revocations = fs::is_regular_file(id.dir / "crl.pem", ec);
  COMUTAR_RETURN_IF_ERROR(check_certificate(id));
  return id;
}

std::map<std::string, std::string> Identity::dds_properties() const {
  const auto file = [&](const char* f) { return "file://" + (dir / f).string(); };
  std::map<std::string, std::string> p{{"dds.sec.auth.plugin", "builtin.PKI-DH"},
          {"dds.sec.auth.builtin.PKI-DH.identity_ca", file("ca.pem")},
          {"dds.sec.auth.builtin.PKI-DH.identity_certificate", file("cert.pem")},
          {"dds.sec.auth.builtin.PKI-DH.private_key", file("key.pem")},
          {"dds.sec.access.plugin", "builtin.Access-Permissions"},
          {"dds.sec.access.builtin.Access-Permissions.permissions_ca", file("ca.pem")},
          {"dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s")},
          {"dds.sec.access.builtin.Access-Permissions.permissions", file("permissions.p7s")},
          {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
  if (revocations) p.emplace("dds.sec.auth.builtin.PKI-DH.identity_crl", file("crl.pem"));
  return p;
}

}  // namespace comutar::security
