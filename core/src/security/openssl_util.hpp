// Small RAII holders and helpers over OpenSSL's libcrypto, for the security module only.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>

#include "comutar/result.hpp"

namespace comutar::security {

struct OpenSslFree {
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(X509* p) const { X509_free(p); }
  void operator()(X509_NAME* p) const { X509_NAME_free(p); }
  void operator()(BIO* p) const { BIO_free(p); }
  void operator()(PKCS7* p) const { PKCS7_free(p); }
  void operator()(BIGNUM* p) const { BN_free(p); }
  void operator()(X509_EXTENSION* p) const { X509_EXTENSION_free(p); }
  void operator()(X509_CRL* p) const { X509_CRL_free(p); }
};
using Key = std::unique_ptr<EVP_PKEY, OpenSslFree>;
using Cert = std::unique_ptr<X509, OpenSslFree>;
using Name = std::unique_ptr<X509_NAME, OpenSslFree>;
using Bio = std::unique_ptr<BIO, OpenSslFree>;
using Pkcs7 = std::unique_ptr<PKCS7, OpenSslFree>;
using Crl = std::unique_ptr<X509_CRL, OpenSslFree>;

// A certificate authority: its certificate and its key.
struct Ca {
  Cert cert;
  Key key;
};

// OpenSSL's last error, as text ("" when it has none).
inline std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  if (e == 0) return {};
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  ERR_clear_error();
  return buf;
}

// The text held by a memory BIO.
std::string bio_text(BIO* b);
// What `write(BIO*)` writes, as text (PEM, a date).
template <class Write>
std::string written(Write&& write) {
  Bio out(BIO_new(BIO_s_mem()));
  if (!out) return {};
  write(out.get());
  return bio_text(out.get());
}

Result<Cert> read_cert(const std::filesystem::path& file);
Result<Key> read_key(const std::filesystem::path& file);
// DIR/ca.pem and DIR/ca.key, the key checked against the certificate.
Result<Ca> read_ca(const std::filesystem::path& dir);
// A PEM certificate revocation list, its signature checked against `ca`.
Result<Crl> read_crl(const std::filesystem::path& file, X509* ca);
// Writes `text` to `file` (replacing it), readable by its owner only when `secret`.
Status write_text(const std::filesystem::path& file, const std::string& text, bool secret = false);
std::string pem_of(X509* cert);
// The first six bytes of the GUID prefix DDS Security derives from a certificate subject
// (security::certified_prefix for a name's subject).
std::array<std::uint8_t, 6> certified_prefix_of(const X509_NAME* subject);

}  // namespace comutar::security
