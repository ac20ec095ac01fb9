// `comutar security revoke`: the fleet's certificate revocation list (security/pki.hpp), which
// DDS Security's PKI-DH plugin checks at every authentication (its identity_crl property).
#include <ctime>

#include "security/identity.hpp"
#include "security/openssl_util.hpp"
#include "security/pki.hpp"

namespace comutar::security {
namespace fs = std::filesystem;
namespace {

std::string hex_of(const ASN1_INTEGER* serial) {
  std::unique_ptr<BIGNUM, OpenSslFree> bn(ASN1_INTEGER_to_BN(serial, nullptr));
  char* hex = bn ? BN_bn2hex(bn.get()) : nullptr;
  std::string out = hex != nullptr ? hex : "?";
  OPENSSL_free(hex);
  return out;
}

// The revocation list of `dir` with `certs` added (and everything revoked before), signed by `ca`.
Result<Crl> revocation_list(const fs::path& dir, const Ca& ca, const std::vector<Cert>& certs, int days) {
  Crl crl(X509_CRL_new());
  std::unique_ptr<ASN1_TIME, decltype(&ASN1_TIME_free)> now(ASN1_TIME_set(nullptr, std::time(nullptr)), ASN1_TIME_free);
  std::unique_ptr<ASN1_TIME, decltype(&ASN1_TIME_free)> next(X509_time_adj_ex(nullptr, days, 0, nullptr), ASN1_TIME_free);
  if (!crl || !now || !next || X509_CRL_set_version(crl.get(), 1) != 1 ||
      X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(ca.cert.get())) != 1 ||
      X509_CRL_set1_lastUpdate(crl.get(), now.get()) != 1 || X509_CRL_set1_nextUpdate(crl.get(), next.get()) != 1) {
    return Error(ErrorCode::kInternal, "cannot make a revocation list: " + openssl_error());
  }
  std::error_code ec;
  if (fs::exists(dir / "crl.pem", ec)) {  // what was revoked before stays revoked
    COMUTAR_ASSIGN_OR_RETURN(const Crl old, read_crl(dir / "crl.pem", ca.cert.get()));
    const STACK_OF(X509_REVOKED)* revoked = X509_CRL_get_REVOKED(old.get());
    for (int i = 0; i < sk_X509_REVOKED_num(revoked); ++i) {
      X509_CRL_add0_revoked(crl.get(), X509_REVOKED_dup(sk_X509_REVOKED_value(revoked, i)));
    }
  }
  for (const Cert& cert : certs) {
    X509_REVOKED* r = nullptr;
    if (X509_CRL_get0_by_cert(crl.get(), &r, cert.get()) == 1) continue;  // revoked already
    r = X509_REVOKED_new();
    X509_REVOKED_set_serialNumber(r, X509_get_serialNumber(cert.get()));
    X509_REVOKED_set_revocationDate(r, now.get());
    X509_CRL_add0_revoked(crl.get(), r);
  }
  X509_CRL_sort(crl.get());
  if (X509_CRL_sign(crl.get(), ca.key.get(), EVP_sha256()) == 0) {
    return Error(ErrorCode::kInternal, "cannot sign the revocation list: " + openssl_error());
  }
  return crl;
}

std::string pem_of(X509_CRL* crl) {
  return written([&](BIO* out) { PEM_write_bio_X509_CRL(out, crl); });
}

}  // namespace

Result<std::vector<std::string>> revoke(const RevokeOptions& options) {
  if (options.names.empty()) return Error(ErrorCode::kInvalidArgument, "no participant to revoke: name at least one");
  COMUTAR_RETURN_IF_ERROR(check_days(options.days));
  COMUTAR_ASSIGN_OR_RETURN(const Ca ca, read_ca(options.dir));
  std::vector<Cert> certs;
  std::vector<std::string> serials;
  for (const std::string& name : options.names) {
    const fs::path file = options.dir / name / "cert.pem";
    auto cert = read_cert(file);
    if (!cert) {
      return Error(ErrorCode::kNotFound, "cannot revoke '" + name + "': " + cert.error().message() + " (a participant of " +
                                             options.dir.string() + "?)");
    }
    if (X509_verify(cert->get(), X509_get0_pubkey(ca.cert.get())) != 1) {
      return Error(ErrorCode::kInvalidArgument, file.string() + ": not issued by " + (options.dir / "ca.pem").string());
    }
    serials.push_back(hex_of(X509_get_serialNumber(cert->get())));
    certs.push_back(std::move(*cert));
  }
  COMUTAR_ASSIGN_OR_RETURN(const Crl crl, revocation_list(options.dir, ca, certs, options.days));
  const std::string text = pem_of(crl.get());
  COMUTAR_RETURN_IF_ERROR(write_text(options.dir / "crl.pem", text));
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(options.dir, ec)) {
    if (entry.is_directory(ec) && fs::is_regular_file(entry.path() / "identity.json", ec)) {
      COMUTAR_RETURN_IF_ERROR(write_text(entry.path() / "crl.pem", text));
    }
  }
  if (ec) return Error(ErrorCode::kInvalidArgument, "cannot list " + options.dir.string() + ": " + ec.message());
  return serials;
}

}  // namespace comutar::security
