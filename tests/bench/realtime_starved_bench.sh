#!/usr/bin/env bash
# Real time on a starved machine (issue 19, docs/reliability.md "Starved CPUs"): the shipped
# policy flies EPISODES real-time benchmark episodes per plate angle through twin + control +
# policy (three processes, UDP loopback, a domain of its own) under three conditions, run one
# after the other in this one run:
#   idle      nothing else of ours running;
#   burners   one CPU burner per core (busy loops at the participants' priority);
#   control   the control participant pinned to CPU 0 together with two burners there (it gets
#             about a third of a core and waits a scheduler slice for each wake-up).
# Prints success (the twin's judge: landed), touchdown speed, the watchdog's trips into the safe
# state (every one is false: no participant dies here) and its holds on late commands, and the
# control participant's brakes on late policy setpoints and its latched holds (setpoint_guard.h).
#
#   tests/bench/realtime_starved_bench.sh [WEIGHTS] [EPISODES] [ANGLES] [SEED]
#   defaults: policy/models/landing_mlp_seed1.pnw, 20, 0.3927,0.7854, 700000
#   PERCH_RT_PRIORITY=N: the three participants run under SCHED_FIFO at N (--rt-priority; root),
#   the burners stay ordinary processes: what a companion computer's flight stack would do.
# About 3.5 s per episode (20 episodes x 2 angles x 3 conditions: ~7 minutes).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PERCH=${PERCH:-$ROOT/build/perch}
WEIGHTS=${1:-$ROOT/policy/models/landing_mlp_seed1.pnw}
EPISODES=${2:-20}
ANGLES=${3:-0.3927,0.7854}
SEED=${4:-700000}
DOMAIN=$((100 + $$ % 100))
OUT=$(mktemp -d)
source "$ROOT/tests/bench/cpu_burners.sh"  # burn, stop_burners
trap 'stop_burners; kill $(jobs -p) 2>/dev/null; rm -rf "$OUT"' EXIT
export PERCH_DDS_PROFILE=perch_participant_udp  # real time: as `perch launch` does

printf "realtime starved-CPU benchmark: %s, %s episodes per angle, seed %s, %s CPUs, participants %s\n" \
  "$(basename "$WEIGHTS")" "$EPISODES" "$SEED" "$(nproc)" "${PERCH_RT_PRIORITY:+SCHED_FIFO }${PERCH_RT_PRIORITY:-ordinary}"
printf "%-9s %-10s %8s %8s %12s %8s %8s %8s %8s\n" condition angle episodes success td_speed trips holds brakes latched
for condition in idle burners control; do
  for angle in ${ANGLES//,/ }; do
    DOMAIN=$((DOMAIN + 1))
    PIN=()
    case $condition in
      burners) burn $(seq 0 $(($(nproc) - 1))) ;;
      control) burn 0 0; PIN=(taskset -c 0) ;;
    esac
    common=(--ns starved --domain $DOMAIN --clock realtime)
    [ -n "${PERCH_RT_PRIORITY:-}" ] && common+=(--rt-priority "$PERCH_RT_PRIORITY")
    "${PIN[@]}" "$PERCH" control "${common[@]}" --setpoint policy --task-of-weights "$WEIGHTS" > "$OUT/control.log" 2>&1 &
    control=$!
    "$PERCH" policy "${common[@]}" --weights "$WEIGHTS" > "$OUT/policy.log" 2>&1 &
    policy=$!
    rc=0
    "$PERCH" twin "${common[@]}" --episodes "$EPISODES" --seed "$SEED" --expect-readers 2 --task-of-weights "$WEIGHTS" \
      --plate-angle "$angle" > "$OUT/twin.log" 2>&1 || rc=$?
    stop_burners
    kill -INT $control $policy 2>/dev/null || true
    wait $control $policy 2>/dev/null || true
    [ $rc -ne 0 ] && echo "twin exited $rc: $(tail -3 "$OUT/twin.log")" >&2
    python3 - "$OUT/twin.log" "$condition" "$angle" "$OUT/control.log" <<'PY'
import re, statistics, sys
log = open(sys.argv[1]).read()
control = open(sys.argv[4]).read()
ends = re.findall(r"finished after \d+ steps \([\d.]+ s\): (\w+) .*?touchdown ([-\d.]+) m/s", log)
landed = sum(1 for outcome, _ in ends if outcome == "landed")
td = [float(v) for _, v in ends if float(v) >= 0]
trips = len(re.findall(r"→ safe state", log))
holds = sum(int(h) for h in re.findall(r"(\d+) holds on late commands", log))
brakes = len(re.findall(r": braking", control))  # control: a policy setpoint 0.1 s late (3 logged per episode at most)
latched = len(re.findall(r"for the rest of the episode", control))  # control: the episode's hold latched
print("%-9s %-10s %8d %7.1f%% %9.2f m/s %8d %8d %8d %8d" % (sys.argv[2], sys.argv[3] + " rad", len(ends),
      100.0 * landed / max(1, len(ends)), statistics.mean(td) if td else -1.0, trips, holds, brakes, latched))
PY
  done
done
