#!/usr/bin/env bash
# BM_TrainOverDds (issue 18, docs/dds.md "Scaling"): physics steps per second streamed to the DDS
# trainer and its Q updates per second, for 1, 2, 4, 8 twin sets, on one host (the default
# loopback profile) and over the network-namespace bridge of tests/cluster/netns.sh (trainer on h0,
# sets alternating h1, h2, discovery server on h0), next to the in-process trainer of the same
# config run in the same invocation (the baseline). Each run flies 16 episodes of 5000 steps in all
# (goal-hovering sets: every episode its whole time limit), so the work per run is the same.
# Also printed: the trainer's CPU seconds per streamed step (ingest + its updates), from which
# docs/dds.md projects a bigger cluster. A program, not a test: it prints a table.
#   sudo bash tests/bench/train_over_dds_bench.sh build/perch [SETS…]
set -uo pipefail
PERCH=$(realpath "$1")
shift
SETS=("$@")
((${#SETS[@]})) || SETS=(1 2 4 8)
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
CONFIG=$ROOT/tests/cluster/cluster_train.toml
. "$ROOT/tests/cluster/netns.sh"
WORK=$(mktemp -d)
TAG=pb$$
NETNS=1
netns_probe || NETNS=0
trap 'netns_down $TAG; rm -rf "$WORK"' EXIT
[ $NETNS = 1 ] && { netns_up "$TAG" 3 || NETNS=0; }
TOTAL_EPISODES=16
STEPS=5000  # 10 s of 2 ms steps
now() { date +%s.%N; }

# One run: N sets, where = local | netns. Prints "steps/s updates/s trainer_cpu_us_per_step".
run_dds() {
  local n=$1 where=$2 d=$((150 + RANDOM % 80)) e=$((TOTAL_EPISODES / $1)) i pids=()
  local pre=() tpre=()
  if [ "$where" = netns ]; then
    export PERCH_DISCOVERY_SERVERS=$(netns_ip 0)
    ip netns exec "$TAG-h0" "$PERCH" discovery-server --id 0 --domain $d >"$WORK/ds.log" 2>&1 &
    pids+=($!)
    tpre=(ip netns exec "$TAG-h0")
  else
    unset PERCH_DISCOVERY_SERVERS
  fi
  local t0
  t0=$(now)
  "${tpre[@]}" /usr/bin/time -f "cpu %U %S" "$PERCH" train --source dds --config "$CONFIG" --domain $d \
    --episodes $TOTAL_EPISODES --publish-every 1000 --idle-timeout 60 --quiet >"$WORK/trainer.log" 2>&1 &
  local trainer=$!
  for ((i = 0; i < n; i++)); do
    pre=()
    [ "$where" = netns ] && pre=(ip netns exec "$TAG-h$((1 + i % 2))")
    "${pre[@]}" "$PERCH" control --ns s$i --domain $d --goal-offset 0,0,1 >/dev/null 2>&1 &
    pids+=($!)
    "${pre[@]}" "$PERCH" twin --ns s$i --domain $d --episodes $e --seed $((100 + i)) --time-limit 10 \
      --expect-trainers 1 --discovery-timeout 60 >"$WORK/twin$i.log" 2>&1 &
    pids+=($!)
  done
  wait $trainer
  local t1
  t1=$(now)
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  local line steps updates cpu
  line=$(grep "train --source dds: done:" "$WORK/trainer.log" | tail -1)
  steps=$(echo "$line" | grep -o 'steps received [0-9]*' | grep -o '[0-9]*$')
  updates=$(echo "$line" | grep -o 'updates [0-9]*;' | grep -o '[0-9]*')
  cpu=$(grep -o 'cpu [0-9.]* [0-9.]*' "$WORK/trainer.log" | awk '{print $2 + $3}')
  awk -v s="${steps:-0}" -v u="${updates:-0}" -v a="$t0" -v b="$t1" -v c="${cpu:-0}" \
    'BEGIN {w = b - a; printf "%.0f %.0f %.1f %.1f\n", s / w, u / w, (s > 0 ? 1e6 * c / s : 0), w}'
}

# The baseline: the in-process trainer of the same config, as many Q updates as one DDS run makes.
run_local() {
  local updates=$1 t0 t1
  t0=$(now)
  "$PERCH" train --config "$CONFIG" --updates "$updates" --out "$WORK/local" --quiet >"$WORK/local.log" 2>&1
  t1=$(now)
  local env
  env=$(grep -o '"env_steps": [0-9]*' "$WORK/local/final/state.json" | grep -o '[0-9]*$')
  rm -rf "$WORK/local"
  awk -v u="$updates" -v e="${env:-0}" -v a="$t0" -v b="$t1" \
    'BEGIN {w = b - a; printf "%.0f %.0f %.1f\n", 10 * e / w, u / w, w}'
}

echo "BM_TrainOverDds: $TOTAL_EPISODES episodes x $STEPS steps per run, $(nproc) cores, $(date -u +%F)"
printf "%-22s %6s %14s %11s %18s %8s\n" run sets "steps/s" "updates/s" "trainer us/step" "wall s"
first_updates=""
for where in local netns; do
  [ "$where" = netns ] && [ $NETNS = 0 ] && { echo "(netns runs skipped: network namespaces unavailable)"; continue; }
  for n in "${SETS[@]}"; do
    read -r sps ups cpu wall < <(run_dds "$n" "$where")
    [ -z "$first_updates" ] && first_updates=$(grep "train --source dds: done:" "$WORK/trainer.log" | grep -o 'updates [0-9]*;' | grep -o '[0-9]*')
    printf "%-22s %6s %14s %11s %18s %8s\n" "dds, $where" "$n" "$sps" "$ups" "$cpu" "$wall"
  done
done
read -r lsps lups lwall < <(run_local "${first_updates:-1000}")
printf "%-22s %6s %14s %11s %18s %8s\n" "in-process (baseline)" "-" "$lsps" "$lups" "-" "$lwall"
echo "steps/s: physics steps streamed to the trainer (in-process: 10 x its policy steps)."
echo "Ratios to the in-process baseline: divide each row's steps/s and updates/s by the last row's."
