#!/usr/bin/python3
"""Times the TD3 update of nn_bench in PyTorch and prints both side by side.

Same networks (Fig. B.1 and the MLP variant: hidden 128, LayerNorm in the actor, the action
joined after the trunk in the critic), same sizes (goal 12, obs 20, act 2, mu 10, T = 8),
same batch (256 + demo 128) and the same update: target smoothing, clipped double-Q, both
critics, the actor with the Q-filtered BC loss every second update, Polyak.

  /usr/bin/python3 tests/bench/td3_update_torch.py --nn-bench build/tests/bench/nn_bench --threads 1

Without torch it says so and exits 0 (CI does not need torch). For a fair comparison install
libopenblas0-pthread: without it Debian's torch falls back to the reference BLAS.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

GOAL, OBS, ACT, PRIV, HIDDEN, T = 12, 20, 2, 10, 128, 8
BATCH, DEMO = 256, 128


def build(torch, recurrent):
    nn = torch.nn

    class Net(nn.Module):
        def __init__(self, step_in, late_in, out, layer_norm, tanh):
            super().__init__()
            self.recurrent, self.late_in, self.tanh = recurrent, late_in, tanh
            ln = (lambda: nn.LayerNorm(HIDDEN)) if layer_norm else (lambda: nn.Identity())
            self.l1, self.n1 = nn.Linear(step_in, HIDDEN), ln()
            if recurrent:
                self.l2 = nn.LSTM(HIDDEN, HIDDEN)
            else:
                self.l2, self.n2 = nn.Linear(HIDDEN, HIDDEN), ln()
            self.l3, self.n3 = nn.Linear(HIDDEN + late_in, HIDDEN), ln()
            self.head = nn.Linear(HIDDEN, out)

        def trunk(self, x):  # x: (T, B, step_in), time-major like perch's windows
            a1 = torch.relu(self.n1(self.l1(x)))
            if self.recurrent:
                h, _ = self.l2(a1)
                return h[-1]
            return torch.relu(self.n2(self.l2(a1[-1])))

        def head_from(self, z, late=None):
            j = torch.cat([z, late], dim=1) if self.late_in else z
            y = self.head(torch.relu(self.n3(self.l3(j))))
            return torch.tanh(y) if self.tanh else y

        def forward(self, x, late=None):
            return self.head_from(self.trunk(x), late)

    actor = Net(GOAL + OBS, 0, ACT, True, True)
    critics = [Net(GOAL + OBS + PRIV, ACT, 1, False, False) for _ in range(2)]
    return actor, critics


def time_update(torch, recurrent, seconds):
    import copy
    torch.manual_seed(0)
    actor, critics = build(torch, recurrent)
    actor_t, critics_t = copy.deepcopy(actor), [copy.deepcopy(c) for c in critics]
    for net in [actor_t] + critics_t:
        net.requires_grad_(False)
    opt_a = torch.optim.Adam(actor.parameters(), lr=1e-3)
    opt_c = [torch.optim.Adam(c.parameters(), lr=1e-3) for c in critics]
    n, t = BATCH + DEMO, T if recurrent else 1
    goal = torch.randn(n, GOAL)
    priv = torch.randn(n, PRIV)
    obs, next_obs = torch.randn(t, n, OBS), torch.randn(t, n, OBS)
    action = torch.rand(n, ACT) * 2 - 1
    reward = (torch.arange(n) % 7 == 0).float().unsqueeze(1)
    bootstrap = torch.ones(n, 1)

    def inputs(o):
        g = goal.unsqueeze(0).expand(t, n, GOAL)
        a_in = torch.cat([g, o], dim=2)
        return a_in, torch.cat([a_in, priv.unsqueeze(0).expand(t, n, PRIV)], dim=2)

    step = [0]

    def update():
        step[0] += 1
        with torch.no_grad():
            a_next_in, c_next_in = inputs(next_obs)
            noise = (torch.randn(n, ACT) * 0.2).clamp(-0.5, 0.5)
            a_next = (actor_t(a_next_in) + noise).clamp(-1, 1)
            q_next = torch.min(critics_t[0](c_next_in, a_next), critics_t[1](c_next_in, a_next))
            y = reward + 0.99 * bootstrap * q_next
        a_in, c_in = inputs(obs)
        for c, o in zip(critics, opt_c):
            loss = ((c(c_in, action) - y) ** 2).mean()
            o.zero_grad(set_to_none=True)
            loss.backward()
            o.step()
        if step[0] % 2 == 0:
            critics[0].requires_grad_(False)
            pi = actor(a_in)
            z = critics[0].trunk(c_in)
            q_pi = critics[0].head_from(z, pi)
            with torch.no_grad():
                keep = (critics[0].head_from(z, action) > q_pi)[BATCH:].float()
            bc = (((pi[BATCH:] - action[BATCH:]) ** 2).sum(1, keepdim=True) * keep).sum()
            loss = -q_pi.mean() + bc / 128.0
            opt_a.zero_grad(set_to_none=True)
            loss.backward()
            opt_a.step()
            critics[0].requires_grad_(True)
            with torch.no_grad():
                for src, dst in [(actor, actor_t)] + list(zip(critics, critics_t)):
                    for p, pt in zip(src.parameters(), dst.parameters()):
                        pt.mul_(1 - 5e-3).add_(p, alpha=5e-3)

    for _ in range(4):
        update()
    count, cpu0, wall0 = 0, time.process_time(), time.perf_counter()
    while time.perf_counter() - wall0 < seconds or count < 4:
        update()
        count += 1
    return (time.process_time() - cpu0) / count, (time.perf_counter() - wall0) / count


def perch_numbers(binary, threads):
    with tempfile.NamedTemporaryFile(suffix=".json") as f:
        subprocess.run([binary, f"--eigen_threads={threads}", f"--benchmark_out={f.name}",
                        "--benchmark_out_format=json", "--benchmark_filter=BM_TD3"],
                       capture_output=True, text=True, check=True)
        report = json.load(open(f.name))
    result = {}
    for b in report["benchmarks"]:
        name = "mlp" if "MLP" in b["name"] else "lstm"
        scale = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[b["time_unit"]]
        result[name] = (b["cpu_time"] * scale, b["real_time"] * scale, b["gflop_per_update"])
    return result


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--threads", type=int, default=1, help="threads for torch and Eigen (default 1)")
    p.add_argument("--seconds", type=float, default=5.0, help="timing per network (default 5)")
    p.add_argument("--nn-bench", default="build/tests/bench/nn_bench",
                   help="perch's nn_bench binary (default build/tests/bench/nn_bench)")
    args = p.parse_args()
    if args.threads < 1:
        p.error(f"--threads must be >= 1, got {args.threads}")
    # Same thread count for torch's own pool and the BLAS under it (OpenBLAS reads this at load).
    os.environ["OPENBLAS_NUM_THREADS"] = str(args.threads)
    os.environ["OMP_NUM_THREADS"] = str(args.threads)
    try:
        import torch
    except ImportError as e:
        print(f"torch is not importable ({e}); nothing to compare. "
              "apt-get install python3-torch libopenblas0-pthread to run this.")
        return 0
    torch.set_num_threads(args.threads)
    torch.randn(64, 64) @ torch.randn(64, 64)  # load the BLAS, then see which one it is
    blas = sorted({line.split("/")[-1].strip() for line in open("/proc/self/maps")
                   if "blas" in line.lower()})
    print(f"torch {torch.__version__}, threads {torch.get_num_threads()}, BLAS {blas}")
    ours = perch_numbers(args.nn_bench, args.threads) if os.path.exists(args.nn_bench) else {}
    if not ours:
        print(f"{args.nn_bench} not found: timing torch only")
    print(f"\n{'network':8} {'torch ms (cpu/wall)':>22} {'perch ms (cpu/wall)':>22} "
          f"{'GFLOP':>7} {'torch GF/s':>10} {'perch GF/s':>10} {'speed-up':>9}")
    for name, recurrent in [("mlp", False), ("lstm", True)]:
        t_cpu, t_wall = time_update(torch, recurrent, args.seconds)
        if name in ours:
            p_cpu, p_wall, gflop = ours[name]
            print(f"{name:8} {t_cpu*1e3:10.2f} /{t_wall*1e3:9.2f} {p_cpu*1e3:10.2f} /{p_wall*1e3:9.2f} "
                  f"{gflop:7.3f} {gflop/t_cpu:10.1f} {gflop/p_cpu:10.1f} {t_cpu/p_cpu:8.2f}x")
        else:
            print(f"{name:8} {t_cpu*1e3:10.2f} /{t_wall*1e3:9.2f}")
    print("times are per update; speed-up = torch cpu time / perch cpu time; "
          "GFLOP counted by perch's networks (matrix products only)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
