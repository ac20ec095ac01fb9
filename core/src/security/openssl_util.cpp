#include "security/openssl_util.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "model/input_file.hpp"

namespace comutar::security {

namespace {
constexpr std::size_t kMaxPemFile = 1u << 20;

Result<Bio> bio_of(const std::filesystem::path& file) {
  COMUTAR_ASSIGN_OR_RETURN(const std::string text, read_input_file(file, kMaxPemFile));
  Bio bio(BIO_new(BIO_s_mem()));
  BIO_write(bio.get(), text.data(), static_cast<int>(text.size()));
  return bio;
}
}  // namespace

Result<Cert> read_cert(const std::filesystem::path& file) {
  COMUTAR_ASSIGN_OR_RETURN(Bio bio, bio_of(file));
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) return Error(ErrorCode::kInvalidArgument, file.string() + ": not a PEM certificate (" + openssl_error() + ")");
  return cert;
}

Result<Key> read_key(const std::filesystem::path& file) {
  COMUTAR_ASSIGN_OR_RETURN(Bio bio, bio_of(file));
  Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
  if (!key) return Error(ErrorCode::kInvalidArgument, file.string() + ": not a PEM private key (" + openssl_error() + ")");
  return key;
}

Result<Ca> read_ca(const std::filesystem::path& dir) {
  const std::filesystem::path cert = dir / "ca.pem", key = dir / "ca.key";
  COMUTAR_ASSIGN_OR_RETURN(Cert c, read_cert(cert));
  COMUTAR_ASSIGN_OR_RETURN(Key k, read_key(key));
  if (X509_check_private_key(c.get(), k.get()) != 1) {
    return Error(ErrorCode::kInvalidArgument, key.string() + " is not the key of " + cert.string());
  }
  return Ca{std::move(c), std::move(k)};
}

Result<Crl> read_crl(const std::filesystem::path& file, X509* ca) {
  COMUTAR_ASSIGN_OR_RETURN(Bio bio, bio_of(file));
  Crl crl(PEM_read_bio_X509_CRL(bio.get(), nullptr, nullptr, nullptr));
  if (!crl) return Error(ErrorCode::kInvalidArgument, file.string() + ": not a PEM revocation list (" + openssl_error() + ")");
  if (X509_CRL_verify(crl.get(), X509_get0_pubkey(ca)) != 1) {
    return Error(ErrorCode::kInvalidArgument, file.string() + ": not signed by this fleet's CA");
  }
  return crl;
}

Status write_text(const std::filesystem::path& file, const std::string& text, bool secret) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, secret ? 0600 : 0644);
  if (fd < 0) return Error(ErrorCode::kInvalidArgument, "cannot write " + file.string() + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      return Error(ErrorCode::kInvalidArgument, "cannot write " + file.string() + ": " + std::strerror(e));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0 || ::rename(tmp.c_str(), file.c_str()) != 0) {
    return Error(ErrorCode::kInvalidArgument, "cannot write " + file.string() + ": " + std::strerror(errno));
  }
  return {};
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return n > 0 && data != nullptr ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

std::string pem_of(X509* cert) {
  return written([&](BIO* out) { PEM_write_bio_X509(out, cert); });
}

}  // namespace comutar::security
