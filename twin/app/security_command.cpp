// `perch security init DIR`, `renew DIR ROLE` and `check DIR` (issue 17, docs/security.md):
// create, renew and check the keys, certificates and signed documents DDS Security needs, one
// role per kind of participant (`--security DIR` on the participants: participant_options.cpp).
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>

#include <CLI/CLI.hpp>

#include "twin/app/command.h"
#include "twin/security/security_policy.h"
#include "twin/security/security_store.h"

namespace perch::twin {

CommandRun security_command(CLI::App& sub) {
  sub.require_subcommand(1);
  auto dir = std::make_shared<std::string>();
  auto init = std::make_shared<security::InitOptions>();
  CLI::App* init_cmd = sub.add_subcommand(
      "init", "Create a CA, one certificate + key + signed permissions per role, and the signed governance");
  init_cmd->add_option("dir", *dir, "Directory to create (refused if it already holds a CA key)")->required();
  init_cmd->add_option("--days", init->valid_days, "Validity of the role certificates and permissions, days")
      ->capture_default_str()
      ->check(CLI::Range(1, 36500));
  init_cmd->add_option("--ca-days", init->ca_valid_days, "Validity of the CA certificate, days")
      ->capture_default_str()
      ->check(CLI::Range(1, 36500));
  auto role = std::make_shared<std::string>();
  CLI::App* renew_cmd = sub.add_subcommand(
      "renew", "Re-issue one role's key, certificate and permissions with the directory's CA (a leak, an expiry)");
  renew_cmd->add_option("dir", *dir, "Security directory (with its CA key)")->required()->check(CLI::ExistingDirectory);
  renew_cmd->add_option("role", *role, "Role to renew: twin, control, policy, trainer, bridge, viewer, px4-sim")
      ->required();
  renew_cmd->add_option("--days", init->valid_days, "Validity of the new certificate and permissions, days")
      ->capture_default_str()
      ->check(CLI::Range(1, 36500));
  CLI::App* check_cmd =
      sub.add_subcommand("check", "Verify the chain, signatures and expiry of every role; print what each may do");
  check_cmd->add_option("dir", *dir, "Security directory")->required()->check(CLI::ExistingDirectory);
  sub.footer(
      "Roles: twin, control, policy, trainer, bridge, viewer, px4-sim. Then run participants with "
      "--security DIR (or PERCH_SECURITY=DIR). Exit codes: 0 ok, 1 a check failed or an error.");
  return [dir, init, init_cmd, role, renew_cmd] {
    if (renew_cmd->parsed()) {
      const std::time_t now = std::time(nullptr);
      security::issue_role(*dir, *role, {now - 3600, now + static_cast<std::time_t>(init->valid_days) * 24 * 3600});
      std::printf("perch security: renewed role %s in %s for %d days (copy %s/ to the host that runs it)\n",
                  role->c_str(), dir->c_str(), init->valid_days, role->c_str());
    }
    if (init_cmd->parsed()) {
      init->now = std::time(nullptr);
      security::init_store(*dir, *init);
      std::printf("perch security: wrote a CA and %zu roles to %s (CA key: %s — keep it off the vehicle)\n",
                  security::roles().size(), dir->c_str(), security::ca_key_file(*dir).c_str());
    }
    const security::CheckResult result = security::check_store(*dir);
    std::fputs(result.report.c_str(), stdout);
    return result.ok ? 0 : 1;
  };
}

}  // namespace perch::twin
