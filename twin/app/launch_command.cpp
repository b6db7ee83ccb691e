// `perch launch`: starts one or more twin sets (twin + control, + policy with --policy) as child
// processes, prefixes and collects their logs, and stops them all on Ctrl-C or when one fails.
//
// Exit code: 0 when every set's twin finished its episodes; 10 + i when process #i (the
// numbering printed at start) failed first; 130 on Ctrl-C / SIGTERM; 1 on bad input.
// A set ends with its twin: when the twin exits 0, the set's control (and policy) is stopped.
// With a policy (weights file) a set is: control --setpoint policy, policy --weights, and a twin
// that waits for both readers (--expect-readers 2); all three fly the task that trained the
// weights (--task-of-weights: airframe, dt, policy rate, tilt limit, benchmark starts).
// Across hosts (issue 18, docs/dds.md "Several hosts"): one launch file names each part's host;
// `perch launch --config F --host H` on each host runs H's sets and, if they are H's, the trainer
// (`perch train --source dds`; every twin then waits for it) and the discovery servers ([discovery]).
// A host is done when its twins and trainer are; its discovery servers are stopped then.
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "twin/app/child_process.h"
#include "twin/app/command.h"
#include "twin/app/launch_spec.h"
#include "twin/dds/dds_discovery.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_participant.h"
#include "twin/dds/dds_waiter.h"
#include "twin/security/security_store.h"

namespace perch::twin {
namespace {

struct Proc {
  std::string label;     // "<ns>/<role>"
  std::size_t set = 0;   // its group: set i, then the trainer, then the discovery servers
  bool is_twin = false;  // its group's finisher: a set's twin, or the trainer
  std::unique_ptr<ChildProcess> child;
  std::string partial;  // output after the last newline
  bool stopping = false;
  bool ended = false;
};

// Starts `argv` as process `label` of group `group` (its finisher: a twin or the trainer).
void add_proc(std::vector<Proc>& procs, std::string label, std::size_t group, bool finisher,
              std::vector<std::string> argv) {
  Proc p;
  p.label = std::move(label);
  p.set = group;
  p.is_twin = finisher;
  p.child = std::make_unique<ChildProcess>(std::move(argv));
  procs.push_back(std::move(p));
}

void emit_lines(Proc& p, bool flush) {
  std::size_t start = 0;
  for (std::size_t nl; (nl = p.partial.find('\n', start)) != std::string::npos; start = nl + 1) {
    std::printf("[%s] %.*s\n", p.label.c_str(), static_cast<int>(nl - start), p.partial.data() + start);
  }
  p.partial.erase(0, start);
  if (flush && !p.partial.empty()) {
    std::printf("[%s] %s\n", p.label.c_str(), p.partial.c_str());
    p.partial.clear();
  }
  std::fflush(stdout);
}

// Real time: a process may die beside the others (what the watchdog is for), so the whole domain
// runs the UDP-only participant profile, as realtime_watchdog_test does (idl/qos_profiles.xml: a
// killed process can leave a shared-memory lock taken). Every participant of a domain must use the
// same profile, so it goes to every child (they inherit the environment); a PERCH_DDS_PROFILE the
// user set wins.
void choose_participant_profile(const LaunchSpec& spec) {
  if (spec.discovery.mode != "loopback") return;  // choose_discovery: the network profile, no shared memory either
  const bool any_realtime =
      std::any_of(spec.sets.begin(), spec.sets.end(), [](const SetSpec& s) { return s.clock == "realtime"; });
  if (const char* env = std::getenv("PERCH_DDS_PROFILE"); env != nullptr && *env != '\0') {
    std::printf("launch: DDS participant profile %s for every process (PERCH_DDS_PROFILE)\n", env);
  } else if (any_realtime) {
    ::setenv("PERCH_DDS_PROFILE", kUdpOnlyProfile, 1);
    std::printf("launch: real-time set(s): DDS participant profile %s (UDP only) for every process\n", kUdpOnlyProfile);
  }
}

// Discovery for every child (they inherit the environment): multicast takes the network profile;
// server mode lists the servers, which makes every participant their client on that profile
// (twin/dds/dds_discovery.h). A PERCH_DDS_PROFILE the user set still wins.
void choose_discovery(const DiscoverySpec& d) {
  if (d.mode == "multicast") {
    const char* env = std::getenv("PERCH_DDS_PROFILE");
    if (env == nullptr || *env == '\0') ::setenv("PERCH_DDS_PROFILE", kNetworkProfile, 1);
    std::printf("launch: discovery by multicast (profile %s)\n", std::getenv("PERCH_DDS_PROFILE"));
  } else if (d.mode == "server") {
    const std::string list = to_string(parse_discovery_servers(d.servers, "launch: [discovery] servers"));
    ::setenv(kDiscoveryServersEnv, list.c_str(), 1);
    std::printf("launch: discovery through the server(s) %s\n", list.c_str());
  }
}

// The discovery servers this host runs (server_hosts, or all of them on a single host) and the
// trainer, if it is this host's: groups after the sets.
void start_services(const LaunchSpec& spec, const std::string& host, const std::string& perch,
                    const std::string& domain, std::vector<Proc>& procs) {
  const std::size_t trainer_group = spec.sets.size(), server_group = trainer_group + 1;
  if (spec.discovery.mode == "server") {
    for (std::size_t id = 0; id < spec.discovery.servers.size(); ++id) {
      if (!host.empty() && !spec.discovery.server_hosts.empty() && spec.discovery.server_hosts[id] != host) continue;
      add_proc(procs, "discovery/" + std::to_string(id), server_group, false,
               std::vector<std::string>{perch, "discovery-server", "--id", std::to_string(id), "--domain", domain});
    }
  }
  if (spec.trainer) {
    std::vector<std::string> train{perch,      "train", "--source", "dds", "--config", spec.trainer->config,
                                   "--domain", domain};
    train.insert(train.end(), spec.trainer->args.begin(), spec.trainer->args.end());
    add_proc(procs, "trainer", trainer_group, true, train);
  }
}

// The processes of set i: control, the policy (if the set has one), then the twin (which waits for
// the launch's trainer, wherever it runs, when there is one).
void start_set(const SetSpec& s, std::size_t i, const std::string& perch, const std::string& domain, bool trained,
               std::vector<Proc>& procs) {
  const bool with_policy = !s.policy.empty();
  std::vector<std::string> control{perch, "control", "--ns", s.ns, "--domain", domain, "--clock", s.clock};
  if (with_policy) control.insert(control.end(), {"--setpoint", "policy", "--task-of-weights", s.policy});
  control.insert(control.end(), s.control_args.begin(), s.control_args.end());
  add_proc(procs, s.ns + "/control", i, false, control);
  if (with_policy) {
    std::vector<std::string> policy{perch,  "policy",    "--ns",   s.ns,      "--domain",
                                    domain, "--weights", s.policy, "--clock", s.clock};
    policy.insert(policy.end(), s.policy_args.begin(), s.policy_args.end());
    add_proc(procs, s.ns + "/policy", i, false, policy);
  }
  std::vector<std::string> twin{perch,
                                "twin",
                                "--ns",
                                s.ns,
                                "--domain",
                                domain,
                                "--clock",
                                s.clock,
                                "--episodes",
                                std::to_string(s.episodes),
                                "--seed",
                                std::to_string(s.seed),
                                "--expect-readers",
                                with_policy ? "2" : "1"};
  if (with_policy) twin.insert(twin.end(), {"--task-of-weights", s.policy});
  // A trainer's sets fly learning episodes: a benchmark episode's perch commit would cut the
  // motors inside the trainer's rows.
  if (with_policy && trained) twin.insert(twin.end(), "--learning-episodes");
  if (trained) twin.insert(twin.end(), {"--expect-trainers", "1"});
  twin.insert(twin.end(), s.twin_args.begin(), s.twin_args.end());
  add_proc(procs, s.ns + "/twin", i, true, twin);
}

// Watches the children until every pipe closed: a twin that ends with 0 finishes its set (the
// set's other processes are stopped); any other ending stops every set; a signal stops them all.
class LaunchSupervisor {
 public:
  LaunchSupervisor(std::vector<Proc>& procs, ShutdownSignal& shutdown) : procs_(procs), shutdown_(shutdown) {
    for (const Proc& p : procs_) {
      if (p.set >= set_done_.size()) set_done_.resize(p.set + 1, true);
      if (p.is_twin) set_done_[p.set] = false;  // a group with a finisher is done when it ends with 0
    }
  }

  int run() {
    for (;;) {
      std::vector<pollfd> fds;
      std::vector<std::size_t> who;
      for (std::size_t i = 0; i < procs_.size(); ++i) {
        if (procs_[i].child->output_fd() >= 0) {
          fds.push_back({procs_[i].child->output_fd(), POLLIN, 0});
          who.push_back(i);
        }
      }
      if (fds.empty()) break;
      // The shutdown pipe stays readable once signalled: watch it only until then.
      fds.push_back({signalled_ ? -1 : shutdown_.wake_fd(), POLLIN, 0});
      if (::poll(fds.data(), fds.size(), -1) < 0) continue;
      if (fds.back().revents != 0) {
        signalled_ = true;
        if (failed_ < 0) {
          std::printf("launch: stopping every set (signal)\n");
          stop_all();
        }
      }
      for (std::size_t f = 0; f + 1 < fds.size(); ++f) {
        if (fds[f].revents != 0) on_output(who[f]);
      }
      std::fflush(stdout);
    }
    if (failed_ >= 0) return 10 + failed_;
    if (shutdown_.requested()) return 130;
    if (std::find(set_done_.begin(), set_done_.end(), false) != set_done_.end()) return 1;
    const bool trainer = std::any_of(procs_.begin(), procs_.end(), [](const Proc& p) { return p.label == "trainer"; });
    std::printf("launch: every set finished%s\n", trainer ? ", and the trainer" : "");
    return 0;
  }

 private:
  void on_output(std::size_t i) {
    Proc& p = procs_[i];
    const bool open = p.child->read_output(p.partial);
    emit_lines(p, !open);
    if (open) return;
    // End of output: the child ended (or closed its output; wait for it).
    const int code = p.child->wait_for(std::chrono::seconds(5)).value_or(p.child->terminate());
    p.ended = true;
    std::printf("launch: %s exited with code %d\n", p.label.c_str(), code);
    if (p.stopping || shutdown_.requested()) return;
    if (p.is_twin && code == 0) {
      set_done_[p.set] = true;
      stop_set(p.set);
      // Everything with an end has ended: stop what serves it (discovery servers).
      if (std::find(set_done_.begin(), set_done_.end(), false) == set_done_.end()) stop_all();
    } else if (failed_ < 0) {
      failed_ = static_cast<int>(i);
      std::printf("launch: process #%d %s failed (code %d): stopping every set\n", failed_, p.label.c_str(), code);
      stop_all();
    }
  }
  void stop_set(std::size_t set) {
    for (auto& p : procs_) {
      if (p.set == set && !p.ended && !p.stopping) {
        p.stopping = true;
        ::kill(p.child->pid(), SIGTERM);
      }
    }
  }
  void stop_all() {
    for (std::size_t s = 0; s < set_done_.size(); ++s) stop_set(s);
  }

  std::vector<Proc>& procs_;
  std::vector<bool> set_done_;
  ShutdownSignal& shutdown_;
  int failed_ = -1;
  bool signalled_ = false;
};

int run_launch(const LaunchSpec& whole, const std::string& host) {
  validate(whole, /*check_files=*/false);
  const LaunchSpec spec = for_host(whole, host);
  validate(spec);           // this host's files
  ShutdownSignal shutdown;  // before any child: they inherit nothing of it (exec unblocks)
  const std::string perch = self_executable();
  const std::string domain = std::to_string(spec.domain_id);
  if (!host.empty()) {
    std::printf("launch: host %s: %zu of %zu set(s)%s\n", host.c_str(), spec.sets.size(), whole.sets.size(),
                spec.trainer ? " and the trainer" : "");
  }
  choose_participant_profile(spec);
  choose_discovery(spec.discovery);
  // Children inherit the environment: every participant loads its role from this directory.
  if (!spec.security.empty()) ::setenv(security::kSecurityEnv, spec.security.c_str(), 1);
  if (const auto dir = security::security_dir_from_env(); !dir.empty()) {
    std::printf("launch: DDS Security for every process, from %s\n", dir.c_str());
  }
  std::vector<Proc> procs;
  start_services(spec, host, perch, domain, procs);
  for (std::size_t i = 0; i < spec.sets.size(); ++i) {
    start_set(spec.sets[i], i, perch, domain, whole.trainer.has_value(), procs);
  }
  for (std::size_t i = 0; i < procs.size(); ++i) {
    std::printf("launch: process #%zu %s (pid %d)\n", i, procs[i].label.c_str(), procs[i].child->pid());
  }
  std::fflush(stdout);
  return LaunchSupervisor(procs, shutdown).run();
}

}  // namespace

CommandRun launch_command(CLI::App& sub) {
  auto spec = std::make_shared<LaunchSpec>();
  auto file = std::make_shared<std::string>();
  auto namespaces = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"twin0"});
  auto set = std::make_shared<SetSpec>();
  sub.add_option("--config", *file,
                 "Launch file (TOML: domain, [[set]] ns/episodes/seed/clock/policy/*_args); "
                 "overrides the flags below")
      ->check(CLI::ExistingFile);
  sub.add_option("--domain", spec->domain_id, "DDS domain id, 0..232")->capture_default_str();
  auto host = std::make_shared<std::string>();
  sub.add_option("--host", *host,
                 "Run only this host's part of the launch file (its sets, and the trainer and discovery servers "
                 "if they are its); default: every part, here");
  add_dds_options(sub);
  sub.add_option("--ns", *namespaces, "Namespaces, one set each (comma separated)")
      ->delimiter(',')
      ->capture_default_str();
  sub.add_option("--episodes", set->episodes, "Episodes per set")->capture_default_str();
  sub.add_option("--seed", set->seed, "Seed of set 0's first episode (set i: seed + 1000 i)")->capture_default_str();
  sub.add_option("--clock", set->clock, "lockstep or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  sub.add_option("--policy", set->policy,
                 "Weights file: each set gets a policy participant flying them (control --setpoint policy; all "
                 "three fly the task that trained them)");
  sub.add_option("--twin-args", set->twin_args, "Extra arguments for every `perch twin` (e.g. \"--time-limit=2\")")
      ->delimiter(' ');
  return [spec, file, namespaces, set, host] {
    LaunchSpec s = *spec;
    if (!file->empty()) {
      s = load_launch_file(*file);
    } else {
      for (std::size_t i = 0; i < namespaces->size(); ++i) {
        SetSpec one = *set;
        one.ns = (*namespaces)[i];
        one.seed = set->seed + 1000 * i;
        s.sets.push_back(one);
      }
    }
    if (!host->empty() && file->empty()) throw std::invalid_argument("launch: --host needs a launch file (--config)");
    return run_launch(s, *host);
  };
}

}  // namespace perch::twin
