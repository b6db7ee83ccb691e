#!/usr/bin/env bash
# The landing benchmark over PX4's interface (issue 16, docs/px4.md): per plate angle, FLIGHTS
# real-time flights of `perch px4-sim` (PX4's topics, controller cascade and offboard rules; start
# heading uniform in [-pi, pi), OFFBOARD engaged by the simulated pilot 0.5-3 s after each start)
# flown by `perch policy` through `perch px4-bridge`, on a loopback DDS domain of its own. Prints a
# table: success (the twin's judge: landed), touchdown speed, the trajectory setpoint's age when
# px4-sim receives it and the heartbeat interval (p50 / p99).
#
#   tests/bench/px4_flight_bench.sh [WEIGHTS] [FLIGHTS] [ANGLES] [SEED] [PX4_VERSION]
#   defaults: policy/models/landing_px4_residual_mlp_seed12.pnw, 20, 0.3927,0.7854, 1, 1.15
# Real time: about 10 s per flight (20 flights x 2 angles: ~7 minutes).
# PX4_BENCH_SECURITY=DIR: every angle is flown twice in the same run, without and then with DDS
# Security on all three participants (`perch security init DIR`, issue 17), and the setpoint age
# with security on / off is printed (the cost of security on the bridge's hop).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PERCH=${PERCH:-$ROOT/build/perch}
WEIGHTS=${1:-$ROOT/policy/models/landing_px4_residual_mlp_seed12.pnw}
FLIGHTS=${2:-20}
ANGLES=${3:-0.3927,0.7854}
SEED=${4:-1}
VERSION=${5:-1.15}
DOMAIN=$((150 + $$ % 80))
OUT=$(mktemp -d)
KEEP=${PX4_BENCH_LOGS:-/tmp/px4_flight_bench_logs.$$}
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$OUT"' EXIT
MODES=(off)
[ -n "${PX4_BENCH_SECURITY:-}" ] && MODES=(off on)
TILT=$(awk 'BEGIN { print 1.2 * 180 / 3.141592653589793 }')  # the policy's MPC_TILTMAX_AIR (task.max_tilt_rad)

printf "px4 flight benchmark: %s, %s flights per angle, seed %s, PX4 v%s interface, domain %s, DDS Security %s\n" \
  "$(basename "$WEIGHTS")" "$FLIGHTS" "$SEED" "$VERSION" "$DOMAIN" "${PX4_BENCH_SECURITY:-off}"
printf "%-8s %-10s %8s %8s %12s %14s %14s %14s\n" security angle flights success td_speed sp_age_p50 sp_age_p99 hb_p99
for mode in "${MODES[@]}"; do
SEC=()
[ "$mode" = on ] && SEC=(--security "$PX4_BENCH_SECURITY")
for angle in ${ANGLES//,/ }; do
  DOMAIN=$((DOMAIN + 1))  # a fresh domain per angle: nothing of the last angle's processes is matched
  "$PERCH" px4-bridge "${SEC[@]}" --domain $DOMAIN --ns bench --px4-version $VERSION --scene-goal --plate-angle $angle \
    > "$OUT/bridge_$angle.log" 2>&1 &
  bridge=$!
  "$PERCH" policy "${SEC[@]}" --domain $DOMAIN --ns bench --clock realtime --weights "$WEIGHTS" > "$OUT/policy_$angle.log" 2>&1 &
  policy=$!
  "$PERCH" px4-sim "${SEC[@]}" --domain $DOMAIN --px4-version $VERSION --plate-angle $angle --flights $FLIGHTS --seed $SEED \
    --param MPC_TILTMAX_AIR=$TILT --results "$OUT/flights_$angle.jsonl" > "$OUT/sim_$angle.log" 2>&1
  for pid in $bridge $policy; do
    if ! kill -0 $pid 2>/dev/null; then  # a participant died during the flights: keep the evidence
      rc=0
      wait $pid || rc=$?
      mkdir -p "$KEEP" && cp "$OUT"/*_$angle.* "$KEEP"/
      echo "a participant ended before px4-sim did (exit $rc); logs in $KEEP" >&2
    fi
  done
  kill -INT $bridge $policy 2>/dev/null || true
  wait $bridge $policy 2>/dev/null || true
  python3 - "$OUT/flights_$angle.jsonl" "$OUT/sim_$angle.log" "$angle" "$mode" "$OUT/ages" <<'PY'
import json, re, statistics, sys
flights = [json.loads(l) for l in open(sys.argv[1])]
log = open(sys.argv[2]).read()
landed = [f for f in flights if f["outcome"] == "landed"]
td = [f["touchdown_speed_mps"] for f in flights if f["touchdown_speed_mps"] >= 0]
m = re.search(r"age at arrival p50 ([\d.na]+) ms, p99 ([\d.na]+) ms; heartbeat interval p50 ([\d.na]+) ms, p99 ([\d.na]+) ms", log)
p50, p99, hb50, hb99 = m.groups() if m else ("?", "?", "?", "?")
outcomes = {}
for f in flights: outcomes[f["outcome"]] = outcomes.get(f["outcome"], 0) + 1
open(sys.argv[5], "a").write("%s %s %s %s\n" % (sys.argv[4], sys.argv[3], p50, p99))
print("%-8s %-10s %8d %7.1f%% %9.2f m/s %11s ms %11s ms %11s ms   %s" % (
    sys.argv[4], sys.argv[3] + " rad", len(flights), 100.0 * len(landed) / max(1, len(flights)),
    statistics.mean(td) if td else -1.0, p50, p99, hb99, " ".join("%s %d" % kv for kv in sorted(outcomes.items()))))
PY
done
done
if [ "${#MODES[@]}" -eq 2 ]; then
  python3 - "$OUT/ages" <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1])]
age = {(m, a): (float(p50), float(p99)) for m, a, p50, p99 in rows if p50 not in ("?", "nan")}
for a in sorted({a for _, a, _, _ in rows}):
    if ("off", a) in age and ("on", a) in age:
        (p50_off, p99_off), (p50_on, p99_on) = age[("off", a)], age[("on", a)]
        print("DDS Security at %s rad: setpoint age secure / plain = %.2f (p50), %.2f (p99)" %
              (a, p50_on / p50_off, p99_on / p99_off))
PY
fi
