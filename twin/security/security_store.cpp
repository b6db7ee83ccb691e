#include "twin/security/security_store.h"

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "twin/security/security_policy.h"

namespace perch::twin::security {

namespace fs = std::filesystem;

namespace {

constexpr std::time_t kDay = 24 * 3600;

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
}

long random_serial() {
  std::random_device rd;
  return static_cast<long>(std::uniform_int_distribution<unsigned long>(1, 0x7fffffffffffffffUL)(rd));
}

std::time_t parse_utc(const std::string& text, const fs::path& source) {
  std::tm tm{};
  const char* end = strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  if (end == nullptr || *end != '\0') {
    throw std::runtime_error("permissions document '" + source.string() + "': validity '" + text +
                             "' is not YYYY-MM-DDThh:mm:ss");
  }
  return timegm(&tm);
}

std::string file_uri(const fs::path& file) { return "file://" + fs::absolute(file).lexically_normal().string(); }

// The grant of the signed permissions `file` (verified against `ca`) for `subject`, valid at `now`.
Grant checked_grant(const fs::path& file, const pki::Certificate& ca, const std::string& subject, std::time_t now) {
  const std::string xml = pki::smime_verify(file, ca);
  const std::string source = std::string("'").append(file.string()).append("'");
  for (Grant& g : parse_permissions(xml, source)) {
    if (g.subject != subject) continue;
    const std::time_t from = parse_utc(g.validity.not_before, file), to = parse_utc(g.validity.not_after, file);
    if (now < from || now > to) {
      throw std::runtime_error("permissions '" + file.string() + "': the grant for " + subject + " is valid from " +
                               g.validity.not_before + " to " + g.validity.not_after + " UTC, not now (" +
                               pki::iso8601_utc(now) + " UTC)");
    }
    return std::move(g);
  }
  throw std::runtime_error("permissions '" + file.string() + "' hold no grant for the certificate's subject " +
                           subject);
}

struct CheckedRole {
  std::string subject;
  pki::Validity validity;
  Grant grant;
};

CheckedRole check_role(const fs::path& dir, const std::string& role_name, std::time_t now) {
  (void)role(role_name);  // a known role
  const RoleFiles f = role_files(dir, role_name);
  const pki::Certificate ca = pki::read_certificate(ca_certificate_file(dir));
  const pki::Certificate cert = pki::read_certificate(f.certificate);
  pki::verify_certificate(cert, ca, now, "certificate '" + f.certificate.string() + "'");
  if (!pki::key_matches(cert, pki::read_key(f.key))) {
    throw std::runtime_error("private key '" + f.key.string() + "' is not the key of certificate '" +
                             f.certificate.string() + "'");
  }
  (void)pki::smime_verify(governance_file(dir), ca);
  CheckedRole out{pki::subject_rfc2253(cert), pki::validity_of(cert), {}};
  out.grant = checked_grant(f.permissions, ca, out.subject, now);
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  if (v.empty()) return "(nothing)";
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

fs::path security_dir_from_env() {
  const char* env = std::getenv(kSecurityEnv);
  return env == nullptr ? fs::path() : fs::path(env);
}

RoleFiles role_files(const fs::path& dir, const std::string& role) {
  const fs::path r = dir / role;
  return {r / "cert.pem", r / "key.pem", r / "permissions.xml", r / "permissions.p7s"};
}
fs::path ca_certificate_file(const fs::path& dir) { return dir / "ca.cert.pem"; }
fs::path ca_key_file(const fs::path& dir) { return dir / "ca.key.pem"; }
fs::path governance_file(const fs::path& dir) { return dir / "governance.p7s"; }

void issue_role(const fs::path& dir, const std::string& role_name, const pki::Validity& validity) {
  const Role& r = role(role_name);
  const pki::Certificate ca = pki::read_certificate(ca_certificate_file(dir));
  const pki::PrivateKey ca_key = pki::read_key(ca_key_file(dir));
  const RoleFiles f = role_files(dir, r.name);
  fs::create_directories(f.certificate.parent_path());
  const pki::PrivateKey key = pki::generate_key();
  const pki::Certificate cert = pki::issue("perch " + r.name, key, ca, ca_key, validity, random_serial());
  pki::write_key(f.key, key);
  pki::write_certificate(f.certificate, cert);
  const std::string xml = permissions_xml(
      r, pki::subject_rfc2253(cert), {pki::iso8601_utc(validity.not_before), pki::iso8601_utc(validity.not_after)});
  write_text(f.permissions_xml, xml);
  write_text(f.permissions, pki::smime_sign(xml, ca, ca_key));
}

void init_store(const fs::path& dir, const InitOptions& o) {
  if (o.valid_days <= 0 || o.ca_valid_days < o.valid_days) {
    throw std::invalid_argument("security init: need 0 < valid days (" + std::to_string(o.valid_days) +
                                ") <= CA valid days (" + std::to_string(o.ca_valid_days) + ")");
  }
  // A deployed host's directory has no CA key but its certificate, governance and roles: none of
  // it is overwritten either.
  std::vector<fs::path> existing{ca_key_file(dir), ca_certificate_file(dir), governance_file(dir)};
  for (const Role& r : roles()) existing.push_back(dir / r.name);
  for (const fs::path& p : existing) {
    if (fs::exists(p)) {
      throw std::runtime_error("security init: '" + p.string() +
                               "' exists; refusing to overwrite keys or certificates (use another directory, or "
                               "`perch security renew` for one role)");
    }
  }
  fs::create_directories(dir);
  const pki::PrivateKey ca_key = pki::generate_key();
  const pki::Certificate ca =
      pki::make_ca("perch CA", ca_key, {o.now - kDay, o.now + o.ca_valid_days * kDay}, random_serial());
  pki::write_key(ca_key_file(dir), ca_key);
  pki::write_certificate(ca_certificate_file(dir), ca);
  const std::string governance = governance_xml();
  write_text(dir / "governance.xml", governance);
  write_text(governance_file(dir), pki::smime_sign(governance, ca, ca_key));
  // Valid from an hour ago, so a host whose clock is a little behind still accepts them.
  const pki::Validity validity{o.now - 3600, o.now + o.valid_days * kDay};
  for (const Role& r : roles()) issue_role(dir, r.name, validity);
}

std::vector<std::pair<std::string, std::string>> participant_properties(const fs::path& dir, const std::string& role,
                                                                        std::time_t now) {
  if (!fs::is_directory(dir)) {
    throw std::runtime_error("security directory '" + dir.string() + "' does not exist (perch security init)");
  }
  (void)check_role(dir, role, now);
  const RoleFiles f = role_files(dir, role);
  const std::string pki_dh = "dds.sec.auth.builtin.PKI-DH.", access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {pki_dh + "identity_ca", file_uri(ca_certificate_file(dir))},
      {pki_dh + "identity_certificate", file_uri(f.certificate)},
      {pki_dh + "private_key", file_uri(f.key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", file_uri(ca_certificate_file(dir))},
      {access + "governance", file_uri(governance_file(dir))},
      {access + "permissions", file_uri(f.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

CheckResult check_store(const fs::path& dir, std::time_t now) {
  CheckResult out;
  std::ostringstream r;
  r << "security directory " << dir.string() << ", checked at " << pki::iso8601_utc(now) << " UTC\n";
  try {
    const pki::Certificate ca = pki::read_certificate(ca_certificate_file(dir));
    const pki::Validity v = pki::validity_of(ca);
    pki::verify_certificate(ca, ca, now, "CA certificate '" + ca_certificate_file(dir).string() + "'");
    r << "CA: " << pki::subject_rfc2253(ca) << ", valid " << pki::iso8601_utc(v.not_before) << " to "
      << pki::iso8601_utc(v.not_after) << " UTC\n";
    (void)pki::smime_verify(governance_file(dir), ca);
    r << "governance: " << governance_file(dir).string() << ", signed by the CA; topic protection:\n";
    for (const TopicProtection& p : topic_protections()) {
      r << "  submessages " << to_string(p.metadata) << ", payload " << to_string(p.data) << "  " << p.pattern << "  ("
        << p.why << ")\n";
    }
  } catch (const std::exception& e) {
    r << "FAILED: " << e.what() << "\n";
    return {false, r.str()};
  }
  for (const Role& role_entry : roles()) {
    r << "\nrole " << role_entry.name << ": ";
    if (!fs::exists(dir / role_entry.name)) {
      r << "not in this directory (a host holds only the roles it runs)\n";
      continue;
    }
    try {
      const CheckedRole c = check_role(dir, role_entry.name, now);
      r << c.subject << ", certificate valid to " << pki::iso8601_utc(c.validity.not_after) << " UTC: ok\n"
        << "  " << role_entry.what << "\n"
        << "  may publish:   " << joined(c.grant.publish) << "\n"
        << "  may subscribe: " << joined(c.grant.subscribe) << "\n"
        << "  anything else: " << c.grant.default_rule << "\n";
    } catch (const std::exception& e) {
      out.ok = false;
      r << "FAILED: " << e.what() << "\n";
    }
  }
  out.report = r.str();
  return out;
}

}  // namespace perch::twin::security
