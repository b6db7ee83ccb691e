#!/usr/bin/env bash
# The PX4 chain on a starved companion computer (issue 19, docs/reliability.md "Starved CPUs"):
# `perch px4-sim` (PX4's topics and cascade: the flight controller's stand-in) flies FLIGHTS
# flights per plate angle with `perch px4-bridge` and `perch policy` (the shipped PX4 policy),
# real time, a loopback domain of its own, under three conditions run one after the other:
#   idle      nothing else of ours running;
#   burners   one CPU burner per core (busy loops at ordinary priority) beside bridge and policy;
#   pinned    bridge and policy pinned to CPU 0 together with two burners there (about a third
#             of a core between them, a scheduler slice's wait for each wake-up);
#   rt        the pinned condition with bridge and policy under SCHED_FIFO (--rt-priority 10).
# PERCH_CONDITIONS="idle pinned" runs a subset.
# On a drone PX4 runs on its own flight controller, which the companion's load cannot reach, so
# px4-sim runs under SCHED_FIFO 20 (chrt) in every condition: only the companion's side starves.
# Prints success (px4-sim's judge: landed), mean touchdown speed, px4-sim's p99 age of a
# trajectory_setpoint at arrival and p99 heartbeat interval, and the bridge's heartbeat stops other
# than the perch commit's during the flights, each with its reason (a fallback to PX4's
# offboard-loss failsafe: none is expected here).
#
#   tests/bench/realtime_starved_px4_bench.sh [FLIGHTS] [ANGLES] [SEED]
#   defaults: 20, 0.3927,0.7854, 700000. Needs root (SCHED_FIFO). About 6 s per flight
#   (20 flights x 2 angles x 4 conditions: ~16 minutes).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PERCH=${PERCH:-$ROOT/build/perch}
WEIGHTS=$ROOT/policy/models/landing_px4_residual_mlp_seed12.pnw
FLIGHTS=${1:-20}
ANGLES=${2:-0.3927,0.7854}
SEED=${3:-700000}
TILT_DEG=$(python3 -c 'print("%.4f" % (1.2 * 180 / 3.141592653589793))')  # the policy's MPC_TILTMAX_AIR
DOMAIN=$((100 + $$ % 100))
OUT=$(mktemp -d)
source "$ROOT/tests/bench/cpu_burners.sh"  # burn, stop_burners
trap 'stop_burners; kill $(jobs -p) 2>/dev/null; rm -rf "$OUT"' EXIT
export PERCH_DDS_PROFILE=perch_participant_udp  # real time: as `perch launch` does

printf "PX4 chain starved-CPU benchmark: %s, %s flights per angle, seed %s, %s CPUs\n" \
  "$(basename "$WEIGHTS")" "$FLIGHTS" "$SEED" "$(nproc)"
printf "%-9s %-10s %8s %8s %12s %12s %12s %9s\n" condition angle flights success td_speed sp_age_p99 hb_int_p99 hb_stops
for condition in ${PERCH_CONDITIONS:-idle burners pinned rt}; do
  for angle in ${ANGLES//,/ }; do
    DOMAIN=$((DOMAIN + 1))
    rt=()
    PIN=()
    case $condition in
      burners) burn $(seq 0 $(($(nproc) - 1))) ;;
      pinned) burn 0 0; PIN=(taskset -c 0) ;;
      rt) burn 0 0; PIN=(taskset -c 0); rt=(--rt-priority 10) ;;
      *) echo "unknown condition $condition (idle, burners, pinned, rt)" >&2; exit 2 ;;
    esac
    "${PIN[@]}" "$PERCH" px4-bridge --domain $DOMAIN --ns starved --px4-version 1.15 --scene-goal --plate-angle "$angle" "${rt[@]}" \
      > "$OUT/bridge.log" 2>&1 &
    bridge=$!
    "${PIN[@]}" "$PERCH" policy --domain $DOMAIN --ns starved --clock realtime --weights "$WEIGHTS" "${rt[@]}" > "$OUT/policy.log" 2>&1 &
    policy=$!
    rm -f "$OUT/flights.jsonl"
    rc=0
    chrt -f 20 "$PERCH" px4-sim --domain $DOMAIN --px4-version 1.15 --plate-angle "$angle" --flights "$FLIGHTS" \
      --seed "$SEED" --param "MPC_TILTMAX_AIR=$TILT_DEG" --results "$OUT/flights.jsonl" > "$OUT/sim.log" 2>&1 || rc=$?
    stop_burners
    kill -INT $bridge $policy 2>/dev/null || true
    wait $bridge $policy 2>/dev/null || true
    [ $rc -ne 0 ] && echo "px4-sim exited $rc: $(tail -3 "$OUT/sim.log")" >&2
    python3 - "$OUT/flights.jsonl" "$condition" "$angle" "$OUT/bridge.log" "$OUT/sim.log" <<'PY'
import json, os, re, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()] if os.path.exists(sys.argv[1]) else []
landed = sum(1 for r in rows if r["outcome"] == "landed")
td = [r["touchdown_speed_mps"] for r in rows if r["touchdown_speed_mps"] >= 0]
bridge = open(sys.argv[4]).read().splitlines()
# Up to the last episode's end: px4-sim's exit stops the odometry before the bridge gets its SIGINT.
last = max([i for i, l in enumerate(bridge) if re.search(r"episode \d+ ended", l)], default=len(bridge))
stopped = [l for l in bridge[:last] if "offboard heartbeat stopped" in l and "perch commit" not in l]
for l in stopped[:3]:
    print("  " + sys.argv[2] + " " + sys.argv[3] + ": " + l.split("] ", 2)[-1], file=sys.stderr)
stops = len(stopped)
sim = open(sys.argv[5]).read()
age = re.search(r"trajectory_setpoint age at arrival p50 [\d.]+ ms, p99 ([\d.]+) ms", sim)
hb = re.search(r"heartbeat interval p50 [\d.]+ ms, p99 ([\d.]+) ms", sim)
print("%-9s %-10s %8d %7.1f%% %9.2f m/s %9s ms %9s ms %9d" % (sys.argv[2], sys.argv[3] + " rad", len(rows),
      100.0 * landed / max(1, len(rows)), statistics.mean(td) if td else -1.0, age.group(1) if age else "?",
      hb.group(1) if hb else "?", stops))
PY
  done
done
