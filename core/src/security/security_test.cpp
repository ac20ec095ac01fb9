// comutar security init: real certificates and signed documents, checked with OpenSSL as DDS
// Security's plugins check them; the roles' topics; identity folders that are wrong in each way.
#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <openssl/pkcs7.h>
#include <openssl/x509_vfy.h>

#include "model/input_file.hpp"
#include "security/identity.hpp"
#include "security/openssl_util.hpp"
#include "security/pki.hpp"

namespace comutar::security {
namespace {

namespace fs = std::filesystem;

class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("comutar_security_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  Status init(std::vector<Participant> participants, const fs::path& where = {}) {
    InitOptions o;
    o.dir = where.empty() ? dir : where;
    o.participants = std::move(participants);
    return init_security(o);
  }
  static std::string text(const fs::path& f) {
    std::ifstream in(f);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // The signed document's text, verified against the CA as Fast DDS's access control does
  // (the CA in the store, the signer chain-checked, S/MIME text), or "" when it does not verify.
  static std::string verified(const fs::path& p7s, const fs::path& ca_file) {
    auto ca = read_cert(ca_file);
    if (!ca) return {};
    std::unique_ptr<X509_STORE, decltype(&X509_STORE_free)> store(X509_STORE_new(), X509_STORE_free);
    X509_STORE_add_cert(store.get(), ca->get());
    const std::string signed_text = text(p7s);
    Bio in(BIO_new_mem_buf(signed_text.data(), static_cast<int>(signed_text.size())));
    BIO* content = nullptr;
    Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
    Bio indata(content);
    if (!p7) return {};
    Bio out(BIO_new(BIO_s_mem()));
    if (PKCS7_verify(p7.get(), nullptr, store.get(), indata.get(), out.get(), PKCS7_TEXT) != 1) return {};
    return bio_text(out.get());
  }
  fs::path dir;
};

TEST_F(SecurityTest, InitIssuesACaAndAFolderPerParticipantThatVerify) {
  ASSERT_TRUE(init({{"r1", Role::kRobot}, {"dispatcher", Role::kDispatcher}}).ok());
  for (const char* f : {"ca.pem", "ca.key", "governance.xml", "governance.p7s"}) EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  EXPECT_EQ(fs::status(dir / "ca.key").permissions() & fs::perms::group_all, fs::perms::none) << "the CA key is its owner's only";
  EXPECT_EQ(fs::status(dir / "r1" / "key.pem").permissions() & fs::perms::others_all, fs::perms::none);
  auto id = load_identity(dir / "r1");
  ASSERT_TRUE(id.ok()) << id.error().message();
  EXPECT_EQ(id->name, "r1");
  EXPECT_EQ(id->role, Role::kRobot);
  auto cert = read_cert(dir / "r1" / "cert.pem");
  auto ca = read_cert(dir / "ca.pem");
  ASSERT_TRUE(cert.ok() && ca.ok());
  EXPECT_EQ(X509_verify(cert->get(), X509_get0_pubkey(ca->get())), 1);
  char subject[256];
  X509_NAME_oneline(X509_get_subject_name(cert->get()), subject, sizeof subject);
  EXPECT_STREQ(subject, "/O=comutar/CN=r1");
  const std::string permissions = verified(dir / "r1" / "permissions.p7s", dir / "ca.pem");
  ASSERT_FALSE(permissions.empty()) << "the permissions do not verify against the CA";
  EXPECT_NE(permissions.find("<subject_name>CN=r1,O=comutar</subject_name>"), std::string::npos);
  EXPECT_NE(permissions.find("<topic>rt/comutar/auction/bids</topic>"), std::string::npos);
  EXPECT_EQ(permissions.find("rt/comutar/auction/announce"), std::string::npos) << "a robot may not announce";
  const std::string governance = verified(dir / "r1" / "governance.p7s", dir / "ca.pem");
  EXPECT_NE(governance.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(governance.find("<data_protection_kind>ENCRYPT"), std::string::npos);
  EXPECT_NE(verified(dir / "dispatcher" / "permissions.p7s", dir / "ca.pem").find("rt/comutar/auction/announce"),
            std::string::npos);
}

// comutar robot --namespace: r1:robot:warehouse/bot7 grants the body's topics in that namespace,
// in the signed permissions and in the identity the robot loads.
TEST_F(SecurityTest, ARobotsNamespaceIsGrantedAndKeptInItsIdentity) {
  auto p = parse_participant("r1:robot:warehouse/bot7");
  ASSERT_TRUE(p.ok()) << p.error().message();
  EXPECT_EQ(p->ros_namespace, "/warehouse/bot7");
  ASSERT_TRUE(init({*p, {"r2", Role::kRobot}}).ok());
  const std::string permissions = verified(dir / "r1" / "permissions.p7s", dir / "ca.pem");
  EXPECT_NE(permissions.find("<topic>rt/warehouse/bot7/*</topic>"), std::string::npos) << permissions;
  EXPECT_NE(permissions.find("<topic>rt/r1/*</topic>"), std::string::npos);
  auto r1 = load_identity(dir / "r1");
  ASSERT_TRUE(r1.ok()) << r1.error().message();
  EXPECT_EQ(r1->ros_namespace, "/warehouse/bot7");
  EXPECT_TRUE(r1->may_publish("rt/warehouse/bot7/cmd_vel"));
  EXPECT_TRUE(r1->may_publish("rt/r1/cmd_vel"));
  auto r2 = load_identity(dir / "r2");
  ASSERT_TRUE(r2.ok());
  EXPECT_FALSE(r2->may_publish("rt/warehouse/bot7/cmd_vel"));
  EXPECT_EQ(verified(dir / "r2" / "permissions.p7s", dir / "ca.pem").find("warehouse"), std::string::npos);
}

TEST_F(SecurityTest, ASecondInitKeepsTheCaAndIssuesMore) {
  ASSERT_TRUE(init({{"r1", Role::kRobot}}).ok());
  const std::string ca = text(dir / "ca.pem");
  const std::string r1 = text(dir / "r1" / "cert.pem");
  ASSERT_TRUE(init({{"r1", Role::kRobot}, {"r2", Role::kRobot}}).ok());
  EXPECT_EQ(text(dir / "ca.pem"), ca);
  EXPECT_NE(text(dir / "r1" / "cert.pem"), r1) << "r1 issued again (a new key)";
  EXPECT_TRUE(load_identity(dir / "r1").ok());
  EXPECT_TRUE(load_identity(dir / "r2").ok());
}

TEST_F(SecurityTest, BadParticipantsAndFoldersAreClearErrors) {
  EXPECT_NE(parse_participant("r1").error().message().find("expected NAME:ROLE"), std::string::npos);
  EXPECT_NE(parse_participant("r1:admin").error().message().find("unknown role 'admin' (roles: dispatcher, robot"),
            std::string::npos);
  EXPECT_NE(parse_participant("r-1:robot").error().message().find("'-' is not allowed"), std::string::npos);
  EXPECT_EQ(parse_participant("r_1:monitor")->role, Role::kMonitor);
  EXPECT_NE(parse_participant("d:dispatcher:/x").error().message().find("only a robot has a ROS 2 namespace"), std::string::npos);
  EXPECT_NE(parse_participant("r1:robot:/a/b-c").error().message().find("namespace '/a/b-c': token 'b-c'"), std::string::npos)
      << parse_participant("r1:robot:/a/b-c").error().message();
  EXPECT_NE(parse_participant("r1:robot:").error().message().find("is empty"), std::string::npos);
  EXPECT_NE(init({}).error().message().find("no participant"), std::string::npos);
  fs::create_directories(dir);
  std::ofstream(dir / "file") << "x";
  EXPECT_NE(init({{"r1", Role::kRobot}}, dir / "file").error().message().find("exists and is not a folder"), std::string::npos);
  InitOptions o{dir / "d", {{"r1", Role::kRobot}}, 0};
  EXPECT_NE(init_security(o).error().message().find("--days 0 outside"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "d" / "ca.key")) << "nothing written";
}

TEST_F(SecurityTest, AnIdentityThatIsWrongSaysWhy) {
  EXPECT_NE(load_identity(dir / "nobody").error().message().find("no such identity folder"), std::string::npos);
  ASSERT_TRUE(init({{"r1", Role::kRobot}, {"r2", Role::kRobot}}).ok());
  ASSERT_TRUE(init({{"x", Role::kRobot}}, dir / "other").ok());
  // Another CA's certificate.
  fs::copy_file(dir / "other" / "x" / "ca.pem", dir / "r1" / "ca.pem", fs::copy_options::overwrite_existing);
  EXPECT_NE(load_identity(dir / "r1").error().message().find("cert.pem: not signed by"), std::string::npos);
  // A folder that claims another's name.
  std::ofstream(dir / "r2" / "identity.json") << R"({"name": "r1", "role": "robot"})";
  EXPECT_NE(load_identity(dir / "r2").error().message().find("not issued to 'r1'"), std::string::npos);
  std::ofstream(dir / "r2" / "identity.json") << R"({"name": "r2", "role": "root"})";
  EXPECT_NE(load_identity(dir / "r2").error().message().find("unknown role 'root'"), std::string::npos);
  std::ofstream(dir / "r2" / "identity.json") << R"({"name": "r2", "role": "robot"})";
  ASSERT_TRUE(load_identity(dir / "r2").ok());
  fs::copy_file(dir / "other" / "x" / "key.pem", dir / "r2" / "key.pem", fs::copy_options::overwrite_existing);
  EXPECT_NE(load_identity(dir / "r2").error().message().find("key.pem: not the key of"), std::string::npos);
  fs::remove(dir / "r2" / "permissions.p7s");
  EXPECT_NE(load_identity(dir / "r2").error().message().find("permissions.p7s: missing"), std::string::npos);
  std::ofstream(dir / "other" / "x" / "cert.pem") << "not a certificate";
  EXPECT_NE(load_identity(dir / "other" / "x").error().message().find("not a PEM certificate"), std::string::npos);
}

// comutar security revoke: a list signed by the CA, in DIR and every identity folder; a revoked
// identity no longer loads, the others load with the list in their DDS properties; what was
// revoked before stays; an identity issued again is a new certificate, not revoked.
TEST_F(SecurityTest, ARevokedIdentityNoLongerLoadsAndTheOthersCarryTheList) {
  ASSERT_TRUE(init({{"r1", Role::kRobot}, {"r2", Role::kRobot}, {"r3", Role::kRobot}}).ok());
  auto first = revoke({dir, {"r2"}, 30});
  ASSERT_TRUE(first.ok()) << first.error().message();
  ASSERT_EQ(first->size(), 1u);
  for (const char* f : {"crl.pem", "r1/crl.pem", "r2/crl.pem", "r3/crl.pem"}) EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  auto ca = read_cert(dir / "ca.pem");
  ASSERT_TRUE(ca.ok());
  EXPECT_TRUE(read_crl(dir / "crl.pem", ca->get()).ok()) << "signed by the CA";
  auto r2 = load_identity(dir / "r2");
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message().find("r2/cert.pem: revoked on"), std::string::npos) << r2.error().message();
  EXPECT_NE(r2.error().message().find("comutar security init"), std::string::npos) << "says what to do";
  auto r1 = load_identity(dir / "r1");
  ASSERT_TRUE(r1.ok()) << r1.error().message();
  EXPECT_EQ(r1->dds_properties().at("dds.sec.auth.builtin.PKI-DH.identity_crl"), "file://" + (r1->dir / "crl.pem").string());
  // r3 now too: r2 stays revoked.
  ASSERT_TRUE(revoke({dir, {"r3"}, 30}).ok());
  EXPECT_FALSE(load_identity(dir / "r2").ok());
  EXPECT_FALSE(load_identity(dir / "r3").ok());
  EXPECT_TRUE(load_identity(dir / "r1").ok());
  // r2 issued again: a new certificate, and its new folder has the list.
  ASSERT_TRUE(init({{"r2", Role::kRobot}}).ok());
  auto reissued = load_identity(dir / "r2");
  ASSERT_TRUE(reissued.ok()) << reissued.error().message();
  EXPECT_TRUE(reissued->revocations);
  // Bad requests say why; a list not signed by the CA is refused.
  auto unknown = revoke({dir, {"nobody"}, 30});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message().find("cannot revoke 'nobody'"), std::string::npos) << unknown.error().message();
  EXPECT_FALSE(revoke({dir, {}, 30}).ok());
  EXPECT_FALSE(revoke({dir, {"r1"}, 0}).ok());
  const fs::path other = dir.string() + "_other";
  ASSERT_TRUE(init({{"x", Role::kRobot}}, other).ok());
  ASSERT_TRUE(revoke({other, {"x"}, 30}).ok());
  fs::copy_file(other / "crl.pem", dir / "r1" / "crl.pem", fs::copy_options::overwrite_existing);
  auto forged = load_identity(dir / "r1");
  ASSERT_FALSE(forged.ok());
  EXPECT_NE(forged.error().message().find("not signed by this fleet's CA"), std::string::npos) << forged.error().message();
  fs::remove_all(other);
  // A list past its next update (signed by the CA, but not signed again in time) is refused.
  auto ca_both = read_ca(dir);
  ASSERT_TRUE(ca_both.ok());
  Crl stale(X509_CRL_new());
  std::unique_ptr<ASN1_TIME, decltype(&ASN1_TIME_free)> then(ASN1_TIME_set(nullptr, std::time(nullptr) - 7200), ASN1_TIME_free);
  std::unique_ptr<ASN1_TIME, decltype(&ASN1_TIME_free)> lapsed(ASN1_TIME_set(nullptr, std::time(nullptr) - 3600), ASN1_TIME_free);
  ASSERT_EQ(X509_CRL_set_version(stale.get(), 1), 1);
  ASSERT_EQ(X509_CRL_set_issuer_name(stale.get(), X509_get_subject_name(ca_both->cert.get())), 1);
  ASSERT_EQ(X509_CRL_set1_lastUpdate(stale.get(), then.get()), 1);
  ASSERT_EQ(X509_CRL_set1_nextUpdate(stale.get(), lapsed.get()), 1);
  ASSERT_NE(X509_CRL_sign(stale.get(), ca_both->key.get(), EVP_sha256()), 0);
  ASSERT_TRUE(write_text(dir / "r1" / "crl.pem", written([&](BIO* out) { PEM_write_bio_X509_CRL(out, stale.get()); })).ok());
  auto out_of_date = load_identity(dir / "r1");
  ASSERT_FALSE(out_of_date.ok());
  EXPECT_NE(out_of_date.error().message().find("crl.pem: out of date since"), std::string::npos) << out_of_date.error().message();
}

TEST(RolesTest, EachRoleWritesItsOwnTopics) {
  EXPECT_TRUE(may_publish(Role::kRobot, "r1", "rt/comutar/auction/bids"));
  EXPECT_TRUE(may_publish(Role::kRobot, "r1", "rt/r1/localize/pose"));
  EXPECT_FALSE(may_publish(Role::kRobot, "r1", "rt/r2/localize/pose")) << "not under another robot's name";
  EXPECT_FALSE(may_publish(Role::kRobot, "r1", "rt/comutar/auction/announce"));
  EXPECT_FALSE(may_publish(Role::kRobot, "r1", "rt/comutar/auction/award"));
  EXPECT_TRUE(may_publish(Role::kDispatcher, "d", "rt/comutar/auction/announce"));
  EXPECT_TRUE(may_publish(Role::kDispatcher, "d", "rt/comutar/tasks"));
  EXPECT_FALSE(may_publish(Role::kDispatcher, "d", "rt/comutar/auction/bids"));
  EXPECT_FALSE(may_publish(Role::kDispatcher, "d", "rt/comutar/robots"));
  EXPECT_TRUE(may_publish(Role::kMonitor, "m", "rt/comutar/queries"));
  EXPECT_FALSE(may_publish(Role::kMonitor, "m", "rt/comutar/tasks/request"));
  EXPECT_FALSE(may_publish(Role::kMonitor, "m", "rt/comutar/demands"));
  EXPECT_TRUE(may_publish(Role::kOperator, "o", "rt/comutar/tasks/request"));
  EXPECT_FALSE(may_publish(Role::kOperator, "o", "rt/comutar/auction/announce"));
  EXPECT_TRUE(may_publish(Role::kSimulator, "s", "rt/r1/odom"));
  EXPECT_TRUE(may_publish(Role::kSimulator, "s", "rt/clock"));
  EXPECT_FALSE(may_publish(Role::kSimulator, "s", "rt/comutar/auction/bids"));
}

TEST(RolesTest, APrefixIsCertifiedOnlyForItsName) {
  const auto p = certified_prefix("r1");
  EXPECT_EQ(p[0] & 0x80, 0x80);
  char hex[25];
  std::snprintf(hex, sizeof hex, "%02x%02x%02x%02x%02x%02x0a0b0c0d0e0f", p[0], p[1], p[2], p[3], p[4], p[5]);
  EXPECT_TRUE(certifies(hex, "r1"));
  EXPECT_FALSE(certifies(hex, "r2"));
  EXPECT_FALSE(certifies("010f", "r1"));
  EXPECT_FALSE(certifies("010f0a0b0c0d0e0f10111213", "r1"));
  CertifiedNames cached;
  for (int i = 0; i < 3; ++i) {  // computed once, then from the cache: the same answers
    EXPECT_TRUE(cached.certifies(hex, "r1"));
    EXPECT_FALSE(cached.certifies(hex, "r2"));
  }
}

}  // namespace
}  // namespace comutar::security
