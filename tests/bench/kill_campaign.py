#!/usr/bin/env python3
"""Random-kill campaign (issue 19, docs/reliability.md "Random kills").

Each seeded trial starts one twin set (twin + control + policy as three processes, UDP loopback,
a domain of its own), waits for the episode to start, then at a random instant SIGKILLs or
SIGSTOPs one participant (SIGSTOP: for a random time, then SIGCONT), in lockstep or in real
time, and checks the stated contract (docs/dds.md):

  lockstep, control or policy killed   the twin aborts the episode with "no rotor_command for
                                       step k within T s: aborting" and exits 2
  lockstep, stopped shorter than T     the episode completes as if nothing happened (lockstep
                                       is time-free: the same outcome as the unstopped episode)
  lockstep, stopped longer than T      the same abort as a kill
  real time, control killed/stopped    the twin enters its safe state within the command timeout
  (longer than the command timeout)    + 150 ms, and its descent touches down softly (speed below
                                       the judge's 1 m/s limit) or is still descending at the end
  real time, policy killed             the controller holds the position reached
                                       (--setpoint-timeout): no touchdown faster than 1 m/s
  twin killed (either clock)           control and policy survive; a restarted twin (same set)
                                       flies a full episode with them: picked up
  every trial                          no surviving participant dies by a signal or exits with a
                                       code other than its documented ones (0, 2, 130)

With --with-trainer every set also streams its episode to a trainer (`perch train --source dds`,
publishing no weights until SIGINT ends it) and the trainer is a fourth victim:

  trainer killed                       the set flies on as if nothing happened (lockstep: the
                                       undisturbed outcome; real time: no safe state), and a
                                       trainer started after the kill receives the whole episode
                                       from the twin's stream history: every step the twin flew,
                                       no duplicate, none missing
  trainer stopped                      the same, and the stopped trainer itself, continued,
                                       receives the whole episode

The bridge has its own campaign: tests/bench/kill_campaign_bridge.py (px4-sim + px4-bridge + policy).

    tests/bench/kill_campaign.py [--trials 200] [--seed 1] [--perch build/perch] [--with-trainer]
Prints one line per trial and a table of outcomes; exit 1 if any trial broke the contract.
"""
import argparse
import datetime
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WEIGHTS = os.path.join(ROOT, "policy/models/landing_mlp_seed1.pnw")
TRAIN_CONFIG = os.path.join(ROOT, "tests/cluster/cluster_train.toml")  # small and fast: the DDS path is tested
LOCKSTEP_TIMEOUT_S = 2.0
COMMAND_TIMEOUT_S = 0.1
TRIP_BOUND_S = COMMAND_TIMEOUT_S + 0.15
POLICY_PERIOD_STEPS = 10  # the shipped policy's task: 50 Hz over the twin's 2 ms physics step
STAMP = re.compile(r"\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3})\]")


def stamp_of(line):
    m = STAMP.search(line)
    return datetime.datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S.%f").timestamp() if m else None


class Set:
    """Twin + control + policy of one trial, each writing its log to a file."""

    def __init__(self, perch, clock, domain, seed, workdir, trainer=False):
        self.perch, self.clock, self.domain, self.seed, self.dir = perch, clock, str(domain), seed, workdir
        self.trainer = trainer
        self.procs, self.logs = {}, {}

    def start(self, role, tag=""):
        common = ["--ns", "kc", "--domain", self.domain, "--clock", self.clock]
        if role == "trainer":
            args = ["train", "--source", "dds", "--domain", self.domain, "--config", TRAIN_CONFIG,
                    "--out", os.path.join(self.dir, "run" + tag), "--publish-every", "1000000"]
        elif role == "control":
            args = ["control", *common, "--setpoint", "policy", "--task-of-weights", WEIGHTS]
        elif role == "policy":
            args = ["policy", *common, "--weights", WEIGHTS]
        else:
            args = ["twin", *common, "--episodes", "1", "--seed", str(self.seed), "--expect-readers", "2",
                    "--task-of-weights", WEIGHTS, "--plate-angle", "0.3927",
                    "--lockstep-timeout", str(LOCKSTEP_TIMEOUT_S), "--command-timeout", str(COMMAND_TIMEOUT_S)]
            if self.trainer:
                args += ["--expect-trainers", "1"]
        name = role + tag
        self.logs[name] = os.path.join(self.dir, name + ".log")
        env = dict(os.environ, PERCH_DDS_PROFILE="perch_participant_udp")
        self.procs[name] = subprocess.Popen([self.perch, *args], stdout=open(self.logs[name], "w"),
                                            stderr=subprocess.STDOUT, env=env)
        return self.procs[name]

    def log(self, name):
        with open(self.logs[name]) as f:
            return f.read()

    def wait_line(self, name, pattern, timeout_s):
        end = time.time() + timeout_s
        while time.time() < end:
            m = re.search(pattern, self.log(name))
            if m:
                return m
            if self.procs[name].poll() is not None:
                return re.search(pattern, self.log(name))
            time.sleep(0.01)
        return None

    def stop_all(self):
        """SIGINT every process still running; returns {name: exit code} (negative: killed by that signal)."""
        codes = {}
        for name, p in self.procs.items():
            if p.poll() is None:
                p.send_signal(signal.SIGCONT)
                p.send_signal(signal.SIGINT)
        for name, p in self.procs.items():
            try:
                codes[name] = p.wait(timeout=10)
            except subprocess.TimeoutExpired:  # noqa: PERF203
                p.kill()
                codes[name] = "hung"
        return codes


def draw_kind(rng, trainer=False):
    """A trial's clock, victim and signal: its generator's first three draws."""
    victims = ["twin", "control", "policy"] + (["trainer"] if trainer else [])
    return rng.choice(["lockstep", "realtime"]), rng.choice(victims), rng.choice(["KILL", "STOP"])


def trial_rng(seed, i):
    return random.Random(seed * 1000003 + i)


def run_trial(i, rng, perch, domain, reference, keep, trainer=False):
    clock, victim, sig = draw_kind(rng, trainer)
    # The instant: lockstep episodes fly ~1,500 steps in about a second, real-time ones 3 s.
    delay = rng.uniform(0.05, 0.9) if clock == "lockstep" else rng.uniform(0.1, 2.8)
    stop_s = rng.uniform(0.3, 4.0) if sig == "STOP" else 0.0
    seed = 800000 + i
    problems = []
    with tempfile.TemporaryDirectory() as workdir:
        s = Set(perch, clock, domain, seed, workdir, trainer)
        if trainer:
            s.start("trainer")
        s.start("control")
        s.start("policy")
        s.start("twin")
        if not s.wait_line("twin", r"episode 1 started", 30):
            s.stop_all()
            return clock, victim, sig, delay, stop_s, "setup", ["the episode never started:\n" + s.log("twin")[-500:]]
        time.sleep(delay)
        target = s.procs[victim]
        if target.poll() is not None:  # the episode ended before the instant: nothing to kill
            codes = s.stop_all()
            return clock, victim, sig, delay, stop_s, "ended first", check_exits(codes, set())
        t_kill = time.time()
        target.send_signal(signal.SIGKILL if sig == "KILL" else signal.SIGSTOP)
        if sig == "STOP":
            time.sleep(stop_s)
            target.send_signal(signal.SIGCONT)
        dead = {victim} if sig == "KILL" else set()
        if victim == "trainer":
            outcome = check_trainer_contract(s, clock, sig, t_kill, seed, reference, problems)
        else:
            outcome = check_contract(s, clock, victim, sig, stop_s, t_kill, seed, reference, problems)
        if victim == "twin" and sig == "KILL":  # a restarted twin is picked up
            s.start("twin", "_restarted")
            if not s.wait_line("twin_restarted", r"episode 1 finished after \d+ steps", 40):
                problems.append("the restarted twin's episode did not finish:\n" + s.log("twin_restarted")[-400:])
            elif s.wait_line("twin_restarted", r"finished after 0 steps", 0.1):
                problems.append("the restarted twin flew no step")
            outcome += ", restart picked up" if not problems else ""
        codes = s.stop_all()
        problems += check_exits(codes, dead)
        if problems:
            os.makedirs(os.path.join(keep, f"trial_{i}"), exist_ok=True)
            for name, path in s.logs.items():
                shutil.copy(path, os.path.join(keep, f"trial_{i}", name + ".log"))
        return clock, victim, sig, delay, stop_s, outcome, problems


def check_contract(s, clock, victim, sig, stop_s, t_kill, seed, reference, problems):
    if victim == "twin":
        time.sleep(1.0 if sig == "KILL" else 0.5)  # the others must live on without it
        for other in ("control", "policy"):
            if s.procs[other].poll() is not None:
                problems.append(f"{other} ended when the twin was {'killed' if sig == 'KILL' else 'stopped'}")
        if sig == "STOP":
            return finished_outcome(s, problems, 40 if clock == "lockstep" else 20)
        return "survivors alive"
    interrupted = sig == "KILL" or (clock == "lockstep" and stop_s > LOCKSTEP_TIMEOUT_S) or (
        clock == "realtime" and victim == "control" and stop_s > COMMAND_TIMEOUT_S)
    if clock == "lockstep":
        log = s.log("twin")
        done = re.search(r".*episode 1 finished after \d+ steps \([\d.]+ s\): (\w+)", log)
        # The log stamps have ms resolution; and a policy is asked only at its ticks (every
        # POLICY_PERIOD_STEPS physics steps): killed after the last one, the episode needs nothing
        # more from it and ends as if untouched.
        grace = 0.005
        timing = re.search(r"lockstep timing: steps=\d+ wall_s=[\d.]+ steps_per_s=([\d.]+)", log)
        if victim == "policy" and timing:
            grace += POLICY_PERIOD_STEPS / float(timing.group(1))
        if done and done.group(1) != "aborted" and (stamp_of(done.group(0)) or 0) <= t_kill + grace:
            return "ended first"
        if interrupted:
            m = s.wait_line("twin", r"no rotor_command for step \d+ within [\d.]+ s: aborting", LOCKSTEP_TIMEOUT_S + 8)
            if not m:
                problems.append("lockstep: no clear abort after the " + ("kill" if sig == "KILL" else "stop"))
            try:
                code = s.procs["twin"].wait(timeout=10) if m else None
            except subprocess.TimeoutExpired:
                code = "hung"
            if m and code != 2:
                problems.append(f"lockstep abort: twin exit {code}, expected 2")
            return "aborted cleanly" if m else "no abort"
        outcome = finished_outcome(s, problems, 40)
        if reference.get(seed) and outcome != reference[seed]:
            problems.append(f"lockstep stop of {stop_s:.1f} s changed the outcome: {outcome} vs {reference[seed]}")
        return outcome
    # Real time.
    if victim == "control" and interrupted:
        m = s.wait_line("twin", r".*→ safe state.*", 5)
        if not m:
            problems.append("real time: no safe state after the controller stopped")
            return "no safe state"
        trip = stamp_of(m.group(0)) - t_kill
        if trip > TRIP_BOUND_S + 0.01:  # the log stamp has ms resolution
            problems.append(f"real time: safe state after {trip:.3f} s (> {TRIP_BOUND_S:.2f} s)")
        outcome = finished_outcome(s, problems, 30)
        td = s.wait_line("twin", r"touchdown ([-\d.]+) m/s", 0.1)
        speed = float(td.group(1)) if td else -1.0
        if speed > 1.0:
            problems.append(f"real time: the safe state touched down at {speed:.2f} m/s (> 1 m/s)")
        return f"safe state in {trip * 1e3:.0f} ms, {outcome}, touchdown {speed:.2f} m/s"
    outcome = finished_outcome(s, problems, 30)
    if outcome in ("crashed", "tipped_over"):
        td = s.wait_line("twin", r"touchdown ([-\d.]+) m/s", 0.1)
        if td and float(td.group(1)) > 1.0:
            problems.append(f"real time: {outcome} at {float(td.group(1)):.2f} m/s after the {victim} was hit")
    return outcome


def check_trainer_contract(s, clock, sig, t_kill, seed, reference, problems):
    """The set flies on undisturbed; a trainer (restarted after a kill, or the stopped one) gets the
    whole episode."""
    finished = r".*episode 1 finished after (\d+) steps \([\d.]+ s\): (\w+)"
    early = re.search(finished, s.log("twin"))
    if early and (stamp_of(early.group(0)) or 0) <= t_kill + 0.005:
        return "ended first"
    receiver = "trainer"
    if sig == "KILL":
        receiver = "trainer_restarted"
        s.start("trainer", "_restarted")
        # Up before anything may SIGINT it (its handler is installed by then).
        s.wait_line(receiver, r"train --source dds: domain", 20)
    done = s.wait_line("twin", finished, 40)
    if not done:
        problems.append("the episode did not finish")
        return "unfinished"
    steps, outcome = int(done.group(1)), done.group(2)
    if (stamp_of(done.group(0)) or 0) <= t_kill + 0.005:
        return "ended first"
    if clock == "lockstep" and reference.get(seed) and outcome != reference[seed]:
        problems.append(f"the trainer's {sig} changed the outcome: {outcome} vs {reference[seed]}")
    if clock == "realtime" and re.search(r"→ safe state", s.log("twin")):
        problems.append("real time: the trainer's " + sig + " tripped the safe state")
    got = s.wait_line(receiver, r"train --source dds: kc episode 1: (\d+) steps", 20)
    if not got:
        problems.append(f"{receiver} never received the episode")
        return f"{outcome}, episode not received"
    if int(got.group(1)) != steps:
        problems.append(f"{receiver} received {got.group(1)} steps of {steps}")
    # Its report, on SIGINT (it would train on; no weights reach the set: --publish-every).
    s.procs[receiver].send_signal(signal.SIGINT)
    report = s.wait_line(receiver, r"collector: steps \d+, duplicates (\d+), missing (\d+)", 20)
    if not report:
        problems.append(f"{receiver} printed no report")
    elif report.group(1) != "0" or report.group(2) != "0":
        problems.append(f"{receiver}: {report.group(1)} duplicate and {report.group(2)} missing steps")
    return f"{outcome}, all {steps} steps at the {'restarted' if sig == 'KILL' else 'continued'} trainer"


def finished_outcome(s, problems, timeout_s):
    m = s.wait_line("twin", r"episode 1 finished after \d+ steps \([\d.]+ s\): (\w+)", timeout_s)
    if not m:
        problems.append("the episode did not finish")
        return "unfinished"
    return m.group(1)


def check_exits(codes, dead):
    problems = []
    for name, code in codes.items():
        if name in dead:
            continue
        if code == "hung":
            problems.append(f"{name} did not exit on SIGINT")
        elif code not in (0, 2, 130):
            problems.append(f"{name} exited {code}" + (f" (signal {-code})" if isinstance(code, int) and code < 0 else ""))
    return problems


def lockstep_reference(perch, seeds, domain):
    """The undisturbed lockstep outcome of each seed (for the STOP trials and the trainer's)."""
    out = {}
    for seed in seeds:
        with tempfile.TemporaryDirectory() as workdir:
            s = Set(perch, "lockstep", domain, seed, workdir)
            s.start("control")
            s.start("policy")
            s.start("twin")
            m = s.wait_line("twin", r"episode 1 finished after \d+ steps \([\d.]+ s\): (\w+)", 60)
            out[seed] = m.group(1) if m else None
            s.stop_all()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--perch", default=os.path.join(ROOT, "build/perch"))
    ap.add_argument("--only", default="", help="run only the planned trials of CLOCK:VICTIM (e.g. realtime:policy)")
    ap.add_argument("--keep", default="/tmp/kill_campaign_failures", help="logs of trials that broke the contract")
    ap.add_argument("--with-trainer", action="store_true",
                    help="every set streams to a trainer, the trainer is a victim too (another plan)")
    a = ap.parse_args()
    plan = [trial_rng(a.seed, i) for i in range(a.trials)]
    kinds = [draw_kind(trial_rng(a.seed, i), a.with_trainer) for i in range(a.trials)]  # what each trial will draw
    base = os.getpid() % 100
    # Reference outcomes for the lockstep STOP trials, drawn from the same plan.
    stop_seeds = []
    for i in range(a.trials):
        clock, victim, sig = kinds[i]
        if clock == "lockstep" and (victim == "trainer" or (victim != "twin" and sig == "STOP")):
            stop_seeds.append(800000 + i)
    if a.only and not a.only.startswith("lockstep"):
        stop_seeds = []
    reference = lockstep_reference(a.perch, stop_seeds, 1 + (base + 231) % 232)
    print(f"kill campaign: {a.trials} trials, seed {a.seed}, {len(reference)} lockstep references", flush=True)
    table, failures = {}, 0
    for i in range(a.trials):
        if a.only:
            if f"{kinds[i][0]}:{kinds[i][1]}" != a.only:
                continue
        clock, victim, sig, delay, stop_s, outcome, problems = run_trial(i, plan[i], a.perch, 1 + (base + i) % 232,
                                                                        reference, a.keep, a.with_trainer)
        key = (clock, victim, sig)
        row = table.setdefault(key, [0, 0])
        row[0] += 1
        row[1] += 1 if problems else 0
        failures += 1 if problems else 0
        what = f"{sig} at {delay:.2f} s" + (f" for {stop_s:.1f} s" if sig == "STOP" else "")
        print(f"trial {i:3d} {clock:8s} {victim:7s} {what:24s} {outcome}" +
              ("" if not problems else "  CONTRACT BROKEN: " + "; ".join(problems)), flush=True)
    print("\n| clock | victim | signal | trials | contract broken |\n|---|---|---|---|---|")
    for (clock, victim, sig), (n, bad) in sorted(table.items()):
        print(f"| {clock} | {victim} | {sig} | {n} | {bad} |")
    print(f"\n{sum(n for n, _ in table.values())} trials, {failures} broke the contract")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
