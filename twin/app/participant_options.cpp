// Options every DDS participant subcommand shares beyond its own: `--security DIR` (issue 17),
// `--discovery-server LIST` (issue 18) and `--rt-priority N` (issue 19, starved CPUs). Each acts
// when the command line is parsed, before any DDS entity or thread exists, so every participant
// and thread the process starts (and, through the environment, every child) inherits it.
#include <sched.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "twin/app/command.h"
#include "twin/dds/dds_discovery.h"
#include "twin/security/security_store.h"

namespace perch::twin {

void add_dds_options(CLI::App& sub, bool security) {
  sub.add_option_function<std::string>(
      "--discovery-server",
      [](const std::string& list) {
        // Checked now (naming the bad entry), passed on through the environment like --security.
        ::setenv(kDiscoveryServersEnv, to_string(parse_discovery_servers(list)).c_str(), 1);
      },
      "Find the other participants through these Fast DDS discovery servers, IP[:PORT],… (entry i: `perch "
      "discovery-server --id i`; default $PERCH_DISCOVERY_SERVERS; unset: the profile's discovery, docs/dds.md)");
  if (!security) return;
  sub.add_option_function<std::string>(
         "--security",
         [](const std::string& dir) {
           // Through the environment, so this process's participants and every child it starts
           // (perch launch, perch demo) load the same directory (twin/security/security_store.h).
           ::setenv(security::kSecurityEnv, std::filesystem::absolute(dir).c_str(), 1);
         },
         "DDS Security: the directory of `perch security init` (default $PERCH_SECURITY; unset: no security)")
      ->check(CLI::ExistingDirectory);
}

void add_realtime_priority_option(CLI::App& sub) {
  sub.add_option_function<int>(
         "--rt-priority",
         [](int priority) {
           // SCHED_FIFO for the whole process (threads started later inherit it): ahead of every
           // ordinary process on a loaded companion computer, as PX4 runs its modules. The
           // participants block on WaitSets between samples, so they never spin a core.
           sched_param p{};
           p.sched_priority = priority;
           if (::sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
             throw std::runtime_error("--rt-priority " + std::to_string(priority) + ": cannot switch to SCHED_FIFO (" +
                                      std::strerror(errno) + "; needs root or CAP_SYS_NICE)");
           }
         },
         "Real time: run under SCHED_FIFO at this priority, 1..99 (root or CAP_SYS_NICE), ahead of ordinary load")
      ->check(CLI::Range(1, 99));
}

}  // namespace perch::twin
