#include "security/pki.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <openssl/x509v3.h>

#include "model/input_file.hpp"
#include "model/names.hpp"
#include "security/openssl_util.hpp"

namespace comutar::security {
namespace fs = std::filesystem;
namespace {

constexpr const char* kOrganization = "comutar";

Name subject_name(const std::string& name) {
  Name n(X509_NAME_new());
  const auto add = [&](const char* field, const std::string& value) {
    X509_NAME_add_entry_by_txt(n.get(), field, MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(value.c_str()),
                               -1, -1, 0);
  };
  add("O", kOrganization);
  add("CN", name);
  return n;
}

Result<Key> make_key() {
  Key key(EVP_EC_gen("P-256"));
  if (!key) return Error(ErrorCode::kInternal, "cannot make an EC P-256 key: " + openssl_error());
  return key;
}

Status add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  std::unique_ptr<X509_EXTENSION, OpenSslFree> ext(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value));
  if (!ext || X509_add_ext(cert, ext.get(), -1) != 1) {
    return Error(ErrorCode::kInternal, std::string("cannot add the extension ") + value + ": " + openssl_error());
  }
  return {};
}

// A certificate for `name`'s key, signed by the issuer (itself when `issuer` is null: the CA).
Result<Cert> make_cert(const std::string& name, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, int days) {
  Cert cert(X509_new());
  X509_set_version(cert.get(), 2);
  std::unique_ptr<BIGNUM, OpenSslFree> serial(BN_new());
  BN_rand(serial.get(), 120, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY);
  BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(cert.get()));
  X509_gmtime_adj(X509_getm_notBefore(cert.get()), -3600);  // an hour of clock skew between machines
  X509_time_adj_ex(X509_getm_notAfter(cert.get()), days, 0, nullptr);
  X509_set_pubkey(cert.get(), key);
  Name subject = subject_name(name);
  X509_set_subject_name(cert.get(), subject.get());
  X509_set_issuer_name(cert.get(), issuer != nullptr ? X509_get_subject_name(issuer) : subject.get());
  X509* signer = issuer != nullptr ? issuer : cert.get();
  const bool ca = issuer == nullptr;
  COMUTAR_RETURN_IF_ERROR(add_extension(cert.get(), signer, NID_basic_constraints, ca ? "critical,CA:TRUE" : "CA:FALSE"));
  COMUTAR_RETURN_IF_ERROR(
      add_extension(cert.get(), signer, NID_key_usage, ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "critical,digitalSignature"));
  COMUTAR_RETURN_IF_ERROR(add_extension(cert.get(), signer, NID_subject_key_identifier, "hash"));
  if (X509_sign(cert.get(), issuer_key != nullptr ? issuer_key : key, EVP_sha256()) == 0) {
    return Error(ErrorCode::kInternal, "cannot sign the certificate of " + name + ": " + openssl_error());
  }
  return cert;
}

std::string pem_of(EVP_PKEY* key) {
  return written([&](BIO* out) { PEM_write_bio_PrivateKey(out, key, nullptr, nullptr, 0, nullptr, nullptr); });
}

// `text` signed by the CA as S/MIME (what `openssl smime -sign -text` writes, and DDS Security reads).
Result<std::string> signed_by(const std::string& text, X509* ca, EVP_PKEY* ca_key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Pkcs7 p7(PKCS7_sign(ca, ca_key, nullptr, in.get(), flags));
  if (!p7) return Error(ErrorCode::kInternal, "cannot sign: " + openssl_error());
  Bio again(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags) != 1) {
    return Error(ErrorCode::kInternal, "cannot write S/MIME: " + openssl_error());
  }
  return bio_text(out.get());
}

std::string utc(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

constexpr const char* kXmlHead =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\">\n";
constexpr const char* kAllDomains = "<domains><id_range><min>0</min><max>232</max></id_range></domains>";

// Only authenticated participants join; discovery, liveliness and every topic's data are
// encrypted; every topic's readers and writers are checked against the permissions.
std::string governance_xml() {
  std::ostringstream x;
  x << kXmlHead << "  <domain_access_rules>\n    <domain_rule>\n      " << kAllDomains << "\n"
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
       "      <topic_access_rules>\n        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x.str();
}

std::string permissions_xml(const Participant& p, int days) {
  const std::time_t now = std::time(nullptr);
  std::ostringstream x;
  x << kXmlHead << "  <permissions>\n    <grant name=\"" << p.name << "\">\n"
    << "      <subject_name>" << subject_of(p.name) << "</subject_name>\n"
    << "      <validity><not_before>" << utc(now - 3600) << "</not_before><not_after>"
    << utc(now + static_cast<std::time_t>(days) * 86400) << "</not_after></validity>\n"
    << "      <allow_rule>\n        " << kAllDomains << "\n        <publish><topics>\n";
  for (const auto& t : publish_topics(p.role, p.name, p.ros_namespace)) x << "          <topic>" << t << "</topic>\n";
  x << "        </topics></publish>\n        <subscribe><topics><topic>*</topic></topics></subscribe>\n"
    << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
  return x.str();
}

// The CA in `dir`, or a new one written there.
Result<Ca> ca_in(const fs::path& dir, int days) {
  std::error_code ec;
  const fs::path cert = dir / "ca.pem", key = dir / "ca.key";
  if (fs::exists(cert, ec) || fs::exists(key, ec)) return read_ca(dir);
  COMUTAR_ASSIGN_OR_RETURN(Key k, make_key());
  COMUTAR_ASSIGN_OR_RETURN(Cert c, make_cert("comutar CA", k.get(), nullptr, nullptr, std::max(days, 3650)));
  COMUTAR_RETURN_IF_ERROR(write_text(key, pem_of(k.get()), true));
  COMUTAR_RETURN_IF_ERROR(write_text(cert, security::pem_of(c.get())));
  return Ca{std::move(c), std::move(k)};
}

Status issue(const fs::path& dir, const Ca& ca, const Participant& p, int days, const std::string& governance) {
  const fs::path out = dir / p.name;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) return Error(ErrorCode::kInvalidArgument, "cannot create " + out.string() + ": " + ec.message());
  ::chmod(out.c_str(), 0700);
  COMUTAR_ASSIGN_OR_RETURN(Key key, make_key());
  COMUTAR_ASSIGN_OR_RETURN(Cert cert, make_cert(p.name, key.get(), ca.cert.get(), ca.key.get(), days));
  const std::string permissions = permissions_xml(p, days);
  COMUTAR_ASSIGN_OR_RETURN(const std::string signed_permissions, signed_by(permissions, ca.cert.get(), ca.key.get()));
  nlohmann::json identity = {{"name", p.name}, {"role", role_name(p.role)}};
  if (!p.ros_namespace.empty()) identity["namespace"] = p.ros_namespace;
  COMUTAR_RETURN_IF_ERROR(write_text(out / "key.pem", pem_of(key.get()), true));
  COMUTAR_RETURN_IF_ERROR(write_text(out / "cert.pem", security::pem_of(cert.get())));
  COMUTAR_RETURN_IF_ERROR(write_text(out / "ca.pem", security::pem_of(ca.cert.get())));
  COMUTAR_RETURN_IF_ERROR(write_text(out / "governance.p7s", governance));
  COMUTAR_RETURN_IF_ERROR(write_text(out / "permissions.xml", permissions));
  COMUTAR_RETURN_IF_ERROR(write_text(out / "permissions.p7s", signed_permissions));
  // The fleet's revocations (comutar security revoke) go with every identity issued after them.
  if (fs::is_regular_file(dir / "crl.pem", ec)) {
    COMUTAR_ASSIGN_OR_RETURN(const std::string crl, read_input_file(dir / "crl.pem", 1u << 20));
    COMUTAR_RETURN_IF_ERROR(write_text(out / "crl.pem", crl));
  }
  return write_text(out / "identity.json", identity.dump(2) + "\n");
}

}  // namespace

Result<Participant> parse_participant(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) {
    return Error(ErrorCode::kInvalidArgument, "participant '" + spec + "': expected NAME:ROLE, e.g. r1:robot (roles: " + role_names() + ")");
  }
  Participant p;
  p.name = spec.substr(0, colon);
  COMUTAR_RETURN_IF_ERROR(check_ros2_token("participant name", p.name));
  const auto second = spec.find(':', colon + 1);
  COMUTAR_ASSIGN_OR_RETURN(p.role, parse_role(spec.substr(colon + 1, second == std::string::npos ? std::string::npos : second - colon - 1)));
  if (second == std::string::npos) return p;
  if (p.role != Role::kRobot) {
    return Error(ErrorCode::kInvalidArgument, "participant '" + spec + "': only a robot has a ROS 2 namespace (NAME:robot:NAMESPACE)");
  }
  p.ros_namespace = "/" + normalized_ros2_namespace(spec.substr(second + 1));
  if (auto ok = check_ros2_namespace(spec.substr(second + 1)); !ok) {
    return Error(ErrorCode::kInvalidArgument, "participant '" + spec + "': " + ok.error().message());
  }
  return p;
}

std::string subject_of(const std::string& name) { return "CN=" + name + ",O=" + kOrganization; }

std::array<std::uint8_t, 6> certified_prefix(const std::string& name) { return certified_prefix_of(subject_name(name).get()); }

std::array<std::uint8_t, 6> certified_prefix_of(const X509_NAME* subject) {
  unsigned char md[EVP_MAX_MD_SIZE] = {};
  unsigned int length = 0;
  X509_NAME_digest(subject, EVP_sha256(), md, &length);
  // DDS Security 1.1, 9.3.3: bit 0x80 set, then the first 47 bits of the hash.
  std::array<std::uint8_t, 6> p{};
  p[0] = static_cast<std::uint8_t>(0x80 | (md[0] >> 1));
  for (int i = 1; i < 6; ++i) p[i] = static_cast<std::uint8_t>((md[i - 1] << 7) | (md[i] >> 1));
  return p;
}

namespace {
bool prefix_is(const std::string& prefix_hex, const std::array<std::uint8_t, 6>& want) {
  if (prefix_hex.size() < 12) return false;
  for (std::size_t i = 0; i < want.size(); ++i) {
    unsigned byte = 0;
    if (std::sscanf(prefix_hex.substr(2 * i, 2).c_str(), "%2x", &byte) != 1 || byte != want[i]) return false;
  }
  return true;
}
}  // namespace

bool certifies(const std::string& prefix_hex, const std::string& name) {
  return prefix_is(prefix_hex, certified_prefix(name));
}

bool CertifiedNames::certifies(const std::string& prefix_hex, const std::string& name) {
  std::array<std::uint8_t, 6> want{};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = prefixes_.find(name); it != prefixes_.end()) return prefix_is(prefix_hex, it->second);
  }
  want = certified_prefix(name);
  std::lock_guard<std::mutex> lock(mutex_);
  if (prefixes_.size() >= kCachedNames) prefixes_.clear();
  prefixes_.emplace(name, want);
  return prefix_is(prefix_hex, want);
}

Status check_days(int days) {
  constexpr int kMaxDays = 36500;
  if (days >= 1 && days <= kMaxDays) return {};
  return Error(ErrorCode::kInvalidArgument, "--days " + std::to_string(days) + " outside [1, " + std::to_string(kMaxDays) + "]");
}

Status init_security(const InitOptions& options) {
  if (options.participants.empty()) {
    return Error(ErrorCode::kInvalidArgument, "no participant to issue: name each with --participant NAME:ROLE");
  }
  COMUTAR_RETURN_IF_ERROR(check_days(options.days));
  std::error_code ec;
  if (fs::exists(options.dir, ec) && !fs::is_directory(options.dir, ec)) {
    return Error(ErrorCode::kInvalidArgument, options.dir.string() + " exists and is not a folder");
  }
  fs::create_directories(options.dir, ec);
  if (ec) return Error(ErrorCode::kInvalidArgument, "cannot create " + options.dir.string() + ": " + ec.message());
  ::chmod(options.dir.c_str(), 0700);
  COMUTAR_ASSIGN_OR_RETURN(const Ca ca, ca_in(options.dir, options.days));
  const std::string governance = governance_xml();
  COMUTAR_ASSIGN_OR_RETURN(const std::string signed_governance, signed_by(governance, ca.cert.get(), ca.key.get()));
  COMUTAR_RETURN_IF_ERROR(write_text(options.dir / "governance.xml", governance));
  COMUTAR_RETURN_IF_ERROR(write_text(options.dir / "governance.p7s", signed_governance));
  for (const auto& p : options.participants) {
    COMUTAR_RETURN_IF_ERROR(issue(options.dir, ca, p, options.days, signed_governance));
  }
  return {};
}

}  // namespace comutar::security
