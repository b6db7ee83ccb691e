#!/usr/bin/env python3
"""Random-kill campaign of the PX4 bridge (issue 19, docs/reliability.md "The bridge in the campaign").

The other participants' campaign is tests/bench/kill_campaign.py; this one flies what a real drone
flies: `perch px4-sim` (PX4's topics, cascade and offboard rules: PX4 SITL's stand-in), `perch
px4-bridge` and `perch policy` (the shipped PX4 policy), real time, a loopback domain of its own.
Each seeded trial flies two flights; during the first one's episode, at a random instant, the
bridge is SIGKILLed (then restarted 0.5 s later) or SIGSTOPped for a random time (then continued).
The contract:

  flight 1                 ends landed, or holding in the air until px4-sim's flight timeout
                           (PX4's offboard-loss failsafe: Position mode), never crashed, tipped,
                           slid off or out of bounds, unless the undisturbed flight of the same
                           seed ends that way too
  flight 2                 the restarted (or continued) bridge is picked up: the flight is flown
                           and ends as flight 1 may
  every trial              px4-sim completes both flights and exits 0; the policy survives and
                           exits 130 on SIGINT; a continued or restarted bridge too

    tests/bench/kill_campaign_bridge.py [--trials 24] [--seed 1] [--perch build/perch] [--px4-param NAME=VALUE]
Prints one line per trial and a table; exit 1 if any trial broke the contract.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kill_campaign import ROOT, Set, trial_rng  # noqa: E402  (the same seeded plan per trial)

WEIGHTS = os.path.join(ROOT, "policy/models/landing_px4_residual_mlp_seed12.pnw")
TILT_DEG = "%.4f" % (1.2 * 180 / 3.141592653589793)  # the policy's MPC_TILTMAX_AIR (task.max_tilt_rad)
SAFE = ("landed", "timeout")


class Flight(Set):
    """px4-sim + px4-bridge + policy of one trial, each writing its log to a file (Set's log,
    wait_line and stop_all)."""

    def __init__(self, perch, domain, angle, seed, workdir, params=()):
        super().__init__(perch, "realtime", domain, seed, workdir)
        self.angle = str(angle)
        self.params = [x for p in params for x in ("--param", p)]
        self.bridges = 0

    def start(self, role, flights=2):
        if role == "bridge":
            self.bridges += 1
            name = "bridge%d" % self.bridges
            args = ["px4-bridge", "--domain", self.domain, "--ns", "kb", "--px4-version", "1.15", "--scene-goal",
                    "--plate-angle", self.angle]
        elif role == "policy":
            name, args = role, ["policy", "--domain", self.domain, "--ns", "kb", "--clock", "realtime",
                                "--weights", WEIGHTS]
        else:
            name, args = role, ["px4-sim", "--domain", self.domain, "--px4-version", "1.15", "--plate-angle",
                                self.angle, "--flights", str(flights), "--seed", str(self.seed),
                                "--param", "MPC_TILTMAX_AIR=" + TILT_DEG, *self.params, "--results", self.results()]
        self.logs[name] = os.path.join(self.dir, name + ".log")
        env = dict(os.environ, PERCH_DDS_PROFILE="perch_participant_udp")
        self.procs[name] = subprocess.Popen([self.perch, *args], stdout=open(self.logs[name], "w"),
                                            stderr=subprocess.STDOUT, env=env)
        return self.procs[name]

    def results(self):
        return os.path.join(self.dir, "flights.jsonl")

    def outcomes(self):
        if not os.path.exists(self.results()):
            return []
        with open(self.results()) as f:
            return [json.loads(line)["outcome"] for line in f if line.strip()]

    def finish(self, timeout_s):
        """Waits for px4-sim, then SIGINTs the rest: {name: exit code} ("hung": did not exit)."""
        try:
            self.procs["sim"].wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.procs["sim"].kill()
            self.procs["sim"].wait()
        return self.stop_all()


def undisturbed(perch, domain, angle, seed, params):
    """The trial's two flights with nobody hit (for a flight that did not end safe)."""
    with tempfile.TemporaryDirectory() as d:
        f = Flight(perch, domain, angle, seed, d, params)
        f.start("bridge")
        f.start("policy")
        f.start("sim")
        f.finish(90)
        return f.outcomes()


def run_trial(i, rng, perch, domain, keep, params):
    angle = rng.choice([0.3927, 0.7854])
    sig = rng.choice(["KILL", "STOP"])
    delay = rng.uniform(0.0, 2.6)  # into the episode, which lasts about 2.5 s
    stop_s = rng.uniform(0.05, 3.0) if sig == "STOP" else 0.0
    seed = 900000 + i
    problems = []
    with tempfile.TemporaryDirectory() as d:
        f = Flight(perch, domain, angle, seed, d, params)
        bridge = f.start("bridge")
        f.start("policy")
        f.start("sim")
        if not f.wait_line("bridge1", r"episode 1 started", 30):
            f.finish(5)
            return angle, sig, delay, stop_s, "setup", ["episode 1 never started:\n" + f.log("bridge1")[-400:]]
        time.sleep(delay)
        if sig == "KILL":
            bridge.kill()
            time.sleep(0.5)
            f.start("bridge")
        else:
            bridge.send_signal(signal.SIGSTOP)
            time.sleep(stop_s)
            bridge.send_signal(signal.SIGCONT)
        codes = f.finish(90)
        outcomes = f.outcomes()
        if codes.get("sim") != 0:
            problems.append(f"px4-sim exited {codes.get('sim')}")
        if len(outcomes) != 2:
            problems.append(f"{len(outcomes)} of 2 flights flown")
        for name, code in codes.items():
            if name == "sim" or (name == "bridge1" and sig == "KILL"):
                continue
            if code not in (0, 130):
                problems.append(f"{name} exited {code}")
        reference = None
        for k, outcome in enumerate(outcomes):
            if outcome in SAFE:
                continue
            reference = reference if reference is not None else undisturbed(perch, domain, angle, seed, params)
            if k >= len(reference) or reference[k] != outcome:
                problems.append(f"flight {k + 1} {outcome}, undisturbed {reference[k] if k < len(reference) else '?'}")
        if problems and keep:
            os.makedirs(keep, exist_ok=True)
            subprocess.run(["cp", "-r", d, os.path.join(keep, "bridge_trial%03d" % i)], check=False)
        return angle, sig, delay, stop_s, "/".join(outcomes) or "none", problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=24)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--perch", default=os.path.join(ROOT, "build/perch"))
    ap.add_argument("--keep", default="/tmp/kill_campaign_failures", help="logs of trials that broke the contract")
    ap.add_argument("--px4-param", action="append", default=[], metavar="NAME=VALUE",
                    help="a PX4 parameter for px4-sim, repeatable (e.g. COM_OF_LOSS_T=0.2)")
    a = ap.parse_args()
    base = os.getpid() % 100
    print(f"bridge kill campaign: {a.trials} trials, seed {a.seed}, PX4 parameters {a.px4_param or 'default'}",
          flush=True)
    table, failures = {}, 0
    for i in range(a.trials):
        angle, sig, delay, stop_s, outcome, problems = run_trial(i, trial_rng(a.seed, i), a.perch,
                                                                 1 + (base + i) % 232, a.keep, a.px4_param)
        row = table.setdefault(sig, [0, 0, {}])
        row[0] += 1
        row[1] += 1 if problems else 0
        row[2][outcome] = row[2].get(outcome, 0) + 1
        failures += 1 if problems else 0
        what = f"{sig} at {delay:.2f} s" + (f" for {stop_s:.1f} s" if sig == "STOP" else ", restarted")
        print(f"trial {i:3d} {angle:.4f} rad bridge {what:28s} flights {outcome}" +
              ("" if not problems else "  CONTRACT BROKEN: " + "; ".join(problems)), flush=True)
    print("\n| clock | victim | signal | trials | contract broken | flight 1 / flight 2 |\n|---|---|---|---|---|---|")
    for sig, (n, bad, outs) in sorted(table.items()):
        what = ", ".join(f"{k} {v}" for k, v in sorted(outs.items()))
        print(f"| realtime | px4-bridge | {sig} | {n} | {bad} | {what} |")
    print(f"\n{sum(r[0] for r in table.values())} trials, {failures} broke the contract")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
