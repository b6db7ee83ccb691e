// `perch security init`'s directory and the checks participant_properties() makes before Fast
// DDS sees a file: every bad file is refused with a message that names it.
#include "twin/security/security_store.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/temp_path.h"
#include "twin/security/pki.h"
#include "twin/security/security_policy.h"

namespace perch::twin::security {
namespace {

namespace fs = std::filesystem;
constexpr std::time_t kDay = 24 * 3600;

std::string read(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& f, const std::string& text) { std::ofstream(f, std::ios::binary | std::ios::trunc) << text; }

// The message of what `f` throws (std::exception), or "" if it does not throw.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

class SecurityStore : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_path("security_store_" +
                           std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    init_store(dir_, {.now = now_});
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::time_t now_ = std::time(nullptr);
};

TEST_F(SecurityStore, InitWritesEveryRoleAndEveryCheckPasses) {
  for (const Role& r : roles()) {
    const RoleFiles f = role_files(dir_, r.name);
    for (const fs::path& p : {f.certificate, f.key, f.permissions_xml, f.permissions}) EXPECT_TRUE(fs::exists(p)) << p;
    EXPECT_EQ(fs::status(f.key).permissions() & (fs::perms::group_all | fs::perms::others_all), fs::perms::none)
        << f.key << " is readable by others";
    const auto props = participant_properties(dir_, r.name, now_);
    ASSERT_EQ(props.size(), 9u);
    EXPECT_EQ(props[0].second, "builtin.PKI-DH");
    EXPECT_EQ(props[3].second, "file://" + fs::absolute(f.key).lexically_normal().string());
    EXPECT_EQ(pki::subject_rfc2253(pki::read_certificate(f.certificate)), "CN=perch " + r.name + ",O=perch");
  }
  const CheckResult c = check_store(dir_, now_);
  EXPECT_TRUE(c.ok) << c.report;
  EXPECT_NE(c.report.find("may publish:   rt/*/perch/position_setpoint"), std::string::npos) << c.report;
}

TEST_F(SecurityStore, ASecondInitIntoTheSameDirectoryIsRefusedAndOverwritesNothing) {
  const std::string ca_key = read(ca_key_file(dir_));
  EXPECT_NE(error_of([&] { init_store(dir_, {.now = now_}); }).find("refusing to overwrite"), std::string::npos);
  EXPECT_EQ(read(ca_key_file(dir_)), ca_key);
}

TEST_F(SecurityStore, ATamperedPermissionsFileIsRefusedNamingIt) {
  const fs::path file = role_files(dir_, "viewer").permissions;
  std::string signed_doc = read(file);
  // The viewer grants itself the policy's setpoints (the signature stays the CA's).
  const std::string from = "<subscribe>";
  const auto at = signed_doc.find(from);
  ASSERT_NE(at, std::string::npos);
  signed_doc.insert(at, "<publish><topics><topic>rt/*/perch/position_setpoint</topic></topics></publish>\n        ");
  write(file, signed_doc);
  const std::string e = error_of([&] { (void)participant_properties(dir_, "viewer", now_); });
  EXPECT_NE(e.find(file.string()), std::string::npos) << e;
  EXPECT_NE(e.find("does not verify"), std::string::npos) << e;
  const CheckResult c = check_store(dir_, now_);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.report.find("role viewer: FAILED"), std::string::npos) << c.report;
  EXPECT_NE(c.report.find("role policy: CN=perch policy,O=perch"), std::string::npos) << "others still check out";
}

TEST_F(SecurityStore, PermissionsSignedByAnotherCaAreRefused) {
  const fs::path other = dir_ / "other_ca";
  init_store(other, {.now = now_});
  fs::copy_file(role_files(other, "policy").permissions, role_files(dir_, "viewer").permissions,
                fs::copy_options::overwrite_existing);
  const std::string e = error_of([&] { (void)participant_properties(dir_, "viewer", now_); });
  EXPECT_NE(e.find("does not verify against the CA"), std::string::npos) << e;
}

// A role's own key chains to the CA but is no S/MIME signer (extendedKeyUsage clientAuth): a
// grant it signed for itself is refused (Fast DDS refuses it too: dds_security_test).
TEST_F(SecurityStore, PermissionsSignedWithARoleKeyAreRefused) {
  const RoleFiles f = role_files(dir_, "viewer");
  std::string xml = pki::smime_verify(f.permissions, pki::read_certificate(ca_certificate_file(dir_)));
  xml.insert(xml.find("<subscribe>"), "<publish><topics><topic>*</topic></topics></publish>\n");
  write(f.permissions, pki::smime_sign(xml, pki::read_certificate(f.certificate), pki::read_key(f.key)));
  const std::string e = error_of([&] { (void)participant_properties(dir_, "viewer", now_); });
  EXPECT_NE(e.find(f.permissions.string()), std::string::npos) << e;
  EXPECT_NE(e.find("does not verify"), std::string::npos) << e;
}

TEST_F(SecurityStore, AnExpiredCertificateIsRefusedNamingIt) {
  issue_role(dir_, "policy", {now_ - 30 * kDay, now_ - kDay});
  const std::string e = error_of([&] { (void)participant_properties(dir_, "policy", now_); });
  EXPECT_NE(e.find(role_files(dir_, "policy").certificate.string()), std::string::npos) << e;
  EXPECT_NE(e.find("certificate has expired"), std::string::npos) << e;
  // Valid again after a renewal.
  issue_role(dir_, "policy", {now_ - kDay, now_ + kDay});
  EXPECT_EQ(error_of([&] { (void)participant_properties(dir_, "policy", now_); }), "");
}

TEST_F(SecurityStore, ACertificateNotYetValidOrAGrantOutOfDateIsRefused) {
  issue_role(dir_, "twin", {now_ + kDay, now_ + 2 * kDay});
  EXPECT_NE(error_of([&] { (void)participant_properties(dir_, "twin", now_); }).find("not yet valid"),
            std::string::npos);
  // Checked a year and a day after init: certificates (365 days) and grants have expired.
  EXPECT_NE(error_of([&] { (void)participant_properties(dir_, "control", now_ + 366 * kDay); }).find("expired"),
            std::string::npos);
}

TEST_F(SecurityStore, AnExpiredGrantUnderAValidCertificateIsRefused) {
  const RoleFiles f = role_files(dir_, "twin");
  const std::string xml = permissions_xml(role("twin"), pki::subject_rfc2253(pki::read_certificate(f.certificate)),
                                          {pki::iso8601_utc(now_ - 10 * kDay), pki::iso8601_utc(now_ - kDay)});
  write(f.permissions,
        pki::smime_sign(xml, pki::read_certificate(ca_certificate_file(dir_)), pki::read_key(ca_key_file(dir_))));
  const std::string e = error_of([&] { (void)participant_properties(dir_, "twin", now_); });
  EXPECT_NE(e.find("the grant for CN=perch twin,O=perch is valid from"), std::string::npos) << e;
  EXPECT_NE(e.find("not now"), std::string::npos) << e;
}

TEST_F(SecurityStore, AKeyOfAnotherRoleOrAMissingFileIsRefusedNamingIt) {
  fs::copy_file(role_files(dir_, "twin").key, role_files(dir_, "control").key, fs::copy_options::overwrite_existing);
  const std::string e = error_of([&] { (void)participant_properties(dir_, "control", now_); });
  EXPECT_NE(e.find("is not the key of certificate"), std::string::npos) << e;
  fs::remove(governance_file(dir_));
  const std::string g = error_of([&] { (void)participant_properties(dir_, "policy", now_); });
  EXPECT_NE(g.find(governance_file(dir_).string() + "' does not exist"), std::string::npos) << g;
  EXPECT_NE(error_of([&] { (void)participant_properties(dir_ / "nowhere", "policy", now_); }).find("does not exist"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)participant_properties(dir_, "pilot", now_); }).find("no security role 'pilot'"),
            std::string::npos);
}

TEST_F(SecurityStore, AHostWithOnlyItsOwnRolesChecksOut) {
  // A companion computer gets the CA certificate, the governance and its roles, not the CA key.
  const fs::path host = dir_ / "companion";
  fs::create_directories(host);
  for (const fs::path& f : {ca_certificate_file(dir_), governance_file(dir_)}) fs::copy_file(f, host / f.filename());
  for (const char* r : {"bridge", "policy"}) fs::copy(dir_ / r, host / r);
  const CheckResult c = check_store(host, now_);
  EXPECT_TRUE(c.ok) << c.report;
  EXPECT_NE(c.report.find("role twin: not in this directory"), std::string::npos) << c.report;
}

}  // namespace
}  // namespace perch::twin::security
