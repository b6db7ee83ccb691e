#pragma once
// A perch security directory (`perch security init DIR`, docs/security.md): one CA that is both
// the identity CA and the permissions CA, the signed governance document, and per role a
// certificate, its private key and its signed permissions document:
//
//   DIR/ca.cert.pem          the CA certificate: every host needs it
//   DIR/ca.key.pem           the CA's private key: keep it off the vehicle (it signs everything)
//   DIR/governance.xml       the governance document (readable copy) and governance.p7s (signed)
//   DIR/<role>/cert.pem      the role's identity certificate, CN "perch <role>"
//   DIR/<role>/key.pem       its private key (0600): only on the host that runs the role
//   DIR/<role>/permissions.xml, permissions.p7s   what the role may publish and subscribe
//
// participant_properties() turns (DIR, role) into the Fast DDS participant properties of the
// DDS Security built-in plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) after checking every
// file itself, so a missing, expired, mis-signed or altered file is refused with a message that
// names it, before Fast DDS would fail with a generic one. No Fast DDS here: the caller puts the
// properties into its DomainParticipantQos (twin/dds/dds_participant.cpp).

#include <ctime>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "twin/security/pki.h"

namespace perch::twin::security {

/// Environment variable naming the security directory every participant of this process (and
/// its children: `perch launch`, `perch demo`) uses; unset or empty: no DDS Security.
inline constexpr const char* kSecurityEnv = "PERCH_SECURITY";

/// The security directory from $PERCH_SECURITY, or empty.
[[nodiscard]] std::filesystem::path security_dir_from_env();

struct RoleFiles {
  std::filesystem::path certificate, key, permissions_xml, permissions;
};
[[nodiscard]] RoleFiles role_files(const std::filesystem::path& dir, const std::string& role);
[[nodiscard]] std::filesystem::path ca_certificate_file(const std::filesystem::path& dir);
[[nodiscard]] std::filesystem::path ca_key_file(const std::filesystem::path& dir);
[[nodiscard]] std::filesystem::path governance_file(const std::filesystem::path& dir);

struct InitOptions {
  std::time_t now = std::time(nullptr);
  int valid_days = 365;  ///< validity of the role certificates and permission grants, days, > 0
  int ca_valid_days = 3650;
};

/// Creates DIR (if needed) with a fresh CA, the governance document and every role of
/// security_policy.h, all signed. Refuses (std::runtime_error) a DIR that already holds a CA key,
/// so no key is ever overwritten.
void init_store(const std::filesystem::path& dir, const InitOptions& options = {});

/// (Re)issues `role`'s key, certificate (validity `validity`) and permissions (the same validity)
/// with the CA of `dir`. init_store() calls it for each role; it also renews one role.
void issue_role(const std::filesystem::path& dir, const std::string& role, const pki::Validity& validity);

/// The Fast DDS properties ("dds.sec.*") of `role` in `dir`, every file checked at `now` first:
/// the CA certificate readable; the role's certificate issued by it and valid; its key matching
/// it; the governance and permissions signatures verifying against the CA; a permissions grant
/// for the certificate's subject, valid at `now`. Throws std::runtime_error naming the file.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> participant_properties(
    const std::filesystem::path& dir, const std::string& role, std::time_t now = std::time(nullptr));

/// `perch security check`: every role's files checked as participant_properties() does, and what
/// each role may publish and subscribe (read back from its signed permissions). `ok` is false if
/// any check failed; `report` says which and why.
struct CheckResult {
  bool ok = true;
  std::string report;
};
[[nodiscard]] CheckResult check_store(const std::filesystem::path& dir, std::time_t now = std::time(nullptr));

}  // namespace perch::twin::security
