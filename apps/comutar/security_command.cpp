// `comutar security init`: a CA and one identity folder per participant; `comutar security
// revoke`: the fleet's revocation list (security/pki.hpp).
#include <iostream>

#include "commands.hpp"
#include "security/pki.hpp"

namespace comutar::cli {

int security_init(const SecurityInitOptions& options) {
  security::InitOptions o;
  o.dir = options.dir;
  o.days = options.days;
  for (const auto& spec : options.participants) {
    auto p = security::parse_participant(spec);
    if (!p) {
      std::cerr << "error: " << p.error().message() << "\n";
      return 1;
    }
    o.participants.push_back(*p);
  }
  if (Status s = security::init_security(o); !s) {
    std::cerr << "error: " << s.message() << "\n";
    return 1;
  }
  std::cout << "CA: " << (o.dir / "ca.pem").string() << " (its key, ca.key, stays in " << o.dir.string() << ")\n";
  for (const auto& p : o.participants) {
    std::cout << p.name << " (" << security::role_name(p.role) << "): --security " << (o.dir / p.name).string()
              << "  [" << security::subject_of(p.name) << ", valid " << o.days << " days]\n";
  }
  return 0;
}

int security_revoke(const SecurityRevokeOptions& options) {
  auto serials = security::revoke({options.dir, options.names, options.days});
  if (!serials) {
    std::cerr << "error: " << serials.error().message() << "\n";
    return 1;
  }
  for (std::size_t i = 0; i < options.names.size(); ++i) {
    std::cout << "revoked " << options.names[i] << " (certificate serial " << (*serials)[i] << ")\n";
  }
  std::cout << "revocation list: " << (options.dir / "crl.pem").string() << ", copied into every identity folder of "
            << options.dir.string() << "; give it to every machine (it is checked at each authentication), and "
            << "sign it again within " << options.days << " days\n";
  return 0;
}

}  // namespace comutar::cli
