#!/usr/bin/env bash
# Training past one machine (issue 18): three hosts as network namespaces on a private bridge
# (netns.sh), Fast DDS discovery servers on h0 and h1 (each the other's backup), the trainer on
# h0, twin sets on h1 and h2, every part started by `perch launch --config F --host H` from one
# launch file (or by hand where the case kills it). Cases:
#   basic         every streamed step reaches the trainer exactly once, attributed to its set;
#                 a weights version reaches both sets' policies
#   loss          the same with 5 % of h2's incoming packets dropped (nftables; counted > 0):
#                 nothing lost, no lockstep timeout
#   kill-set      h1's twin SIGKILLed mid-episode, its set started again: the trainer drops
#                 exactly that partial episode, keeps training on h2's set, and takes the
#                 restarted set's episodes; no other process dies
#   kill-trainer  the trainer SIGKILLed and resumed (--resume): the sets wait, then go on; no
#                 episode learned from twice (cursors), none lost (re-delivered from the sets'
#                 history); weights versions go on past the killed trainer's; a policy that joins
#                 late gets the newest weights
# Usage: cluster_test.sh PERCH [CASE…] (default: every case). Exit 77 (skipped, saying why) where
# network namespaces are unavailable (not root, no bridge, no nft or ping).
set -uo pipefail
PERCH=$(realpath "$1")
shift
CASES=("$@")
((${#CASES[@]})) || CASES=(basic loss kill-set kill-trainer)
HERE=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=netns.sh
. "$HERE/netns.sh"
if ! netns_probe; then
  echo "SKIPPED: network namespaces are not available here (needs root, ip netns, a bridge, nft and ping)"
  exit 77
fi
# Namespaces a killed earlier run left (ctest's timeout SIGKILLs; no EXIT trap then): tags of
# processes that are gone.
for stale in $(ip netns list 2>/dev/null | grep -o '^pc[0-9]*-' | sort -u); do
  pid=${stale#pc}
  pid=${pid%-}
  kill -0 "$pid" 2>/dev/null || netns_down "${stale%-}"
done
TAG=pc$$
DOMAIN=$((120 + $$ % 80))
S=${PERCH_TEST_TIMEOUT_SCALE:-1}  # sanitizer builds run slower: every wait below scales
WORK=$(mktemp -d)
trap 'netns_down $TAG; rm -rf "$WORK"' EXIT
netns_up "$TAG" 3 || { echo "FAILED: could not make the namespaces"; exit 1; }
SERVERS="$(netns_ip 0),$(netns_ip 1)"
CONFIG=$HERE/cluster_train.toml
failures=()
CASE=setup

fail() {
  echo "FAILED ($CASE): $*"
  failures+=("$CASE: $*")
}
expect_eq() {  # what got want
  if [ "$2" = "$3" ]; then echo "  ok: $1 = $2"; else fail "$1: expected $3, got $2"; fi
}
wait_log() {  # file pattern seconds
  local i
  for ((i = 0; i < $3 * 10 * S; i++)); do
    grep -q -- "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  fail "no '$2' in $1 within $3 s"
  return 1
}
# The trainer's last line, field by field.
report() { grep "train --source dds: \(done\|interrupted\):" "$1" | tail -1; }
report_field() {  # log name → the number after "name "
  report "$1" | grep -o "$2 [0-9]*" | head -1 | grep -o '[0-9]*$'
}
ns_episodes() { report "$1" | sed -n "s/.*[(,] *$2 \([0-9]*\) episodes.*/\1/p"; }
ns_steps() { report "$1" | sed -n "s/.*[(,] *$2 [0-9]* episodes\/\([0-9]*\) steps.*/\1/p"; }
# Physics steps of the episodes a set's twin finished, summed ("[ns/twin] … finished after S steps").
twin_steps() {  # ns logs… → sum
  cat "${@:2}" | grep "\[$1/twin\].*episode [0-9]* finished after" | sed 's/.*finished after \([0-9]*\) steps.*/\1/' |
    awk '{s += $1} END {print s + 0}'
}
launch_file() {  # file domain trainer-args(toml array, "" none) policy(0|1) episodes0 episodes1 twin-args(toml array)
  # Without a policy, control hovers 1 m above the goal: every episode flies its whole time limit.
  local set_line='control_args = ["--goal-offset", "0,0,1"]'
  [ "$4" = 1 ] && set_line="policy = \"$WORK/init/final/actor.pnw\""
  {
    echo "domain = $2"
    echo "[discovery]"
    echo "mode = \"server\""
    echo "servers = [\"$(netns_ip 0)\", \"$(netns_ip 1)\"]"
    echo "server_hosts = [\"h0\", \"h1\"]"
    if [ -n "$3" ]; then
      echo "[trainer]"
      echo "host = \"h0\""
      echo "config = \"$CONFIG\""
      echo "args = $3"
    fi
    local i
    for i in 0 1; do
      echo "[[set]]"
      echo "ns = \"twin$i\""
      echo "host = \"h$((i + 1))\""
      [ $i = 0 ] && echo "episodes = $5" || echo "episodes = $6"
      echo "seed = $((11 + 10 * i))"
      echo "$set_line"
      echo "twin_args = $7"
    done
  } >"$1"
}
run_hosts() {  # launch-file log-prefix: every host's part, in parallel; their exit codes in RC
  local i pids=()
  for i in 0 1 2; do
    ip netns exec "$TAG-h$i" timeout $((120 * S)) "$PERCH" launch --config "$1" --host h$i >"$2.h$i.log" 2>&1 &
    pids+=($!)
  done
  RC=()
  for i in 0 1 2; do
    wait "${pids[$i]}"
    RC+=($?)
  done
}

echo "== cluster: hosts $TAG-h0..h2 ($(netns_ip 0)..$(netns_ip 2)), discovery servers $SERVERS, domain $DOMAIN+"
"$PERCH" train --config "$CONFIG" --updates 0 --out "$WORK/init" --quiet >/dev/null || {
  echo "FAILED: initial weights"
  exit 1
}

# Cases basic and loss: two policy sets, 2 episodes each, the trainer in the launch file.
flight_case() {  # domain loss-percent
  local d=$1 f="$WORK/$CASE"
  netns_loss "$TAG" 2 "$2" || { fail "nft rule"; return; }
  launch_file "$f.toml" "$d" '["--episodes", "4", "--publish-every", "20", "--idle-timeout", "60"]' 1 2 2 \
    '["--lockstep-timeout", "10"]'
  run_hosts "$f.toml" "$f"
  expect_eq "launch exit codes h0 h1 h2" "${RC[*]}" "0 0 0"
  local t="$f.h0.log"
  expect_eq "episodes accepted" "$(report_field "$t" "episodes accepted")" 4
  expect_eq "twin0 episodes" "$(ns_episodes "$t" twin0)" 2
  expect_eq "twin1 episodes" "$(ns_episodes "$t" twin1)" 2
  expect_eq "twin0 steps at the trainer = steps its twin flew" "$(ns_steps "$t" twin0)" "$(twin_steps twin0 "$f".h1.log)"
  expect_eq "twin1 steps at the trainer = steps its twin flew" "$(ns_steps "$t" twin1)" "$(twin_steps twin1 "$f".h2.log)"
  expect_eq "duplicate steps" "$(report_field "$t" duplicates)" 0
  expect_eq "missing steps" "$(report_field "$t" missing)" 0
  expect_eq "incomplete episodes" "$(report_field "$t" "incomplete episodes")" 0
  expect_eq "lockstep timeouts" "$(cat "$f".h1.log "$f".h2.log | grep -c 'lockstep timeout\|aborted')" 0
  # A weights version that both sets' policies accepted.
  local v0 v1 common
  v0=$(grep -o 'policy twin0: weights version [0-9]* accepted' "$f.h1.log" | sed 's/.*version \([0-9]*\).*/\1/' | sort)
  v1=$(grep -o 'policy twin1: weights version [0-9]* accepted' "$f.h2.log" | sed 's/.*version \([0-9]*\).*/\1/' | sort)
  common=$(comm -12 <(echo "$v0") <(echo "$v1") | sort -n | tail -1)
  if [ -n "$common" ] && [ "$common" -ge 2 ]; then echo "  ok: weights version $common reached both sets"; else
    fail "no weights version reached both sets (twin0: $(echo $v0), twin1: $(echo $v1))"
  fi
  if [ "$2" -gt 0 ]; then
    local dropped
    dropped=$(netns_exec "$TAG" 2 nft list table inet perch_loss | grep -o 'packets [0-9]*' | grep -o '[0-9]*$')
    if [ "${dropped:-0}" -gt 0 ]; then echo "  ok: $dropped packets dropped on h2's link"; else fail "no packet dropped"; fi
    netns_loss "$TAG" 2 0
  fi
}

# Case kill-set: goal-setpoint sets (episodes fly their whole time limit).
kill_set_case() {  # domain
  local d=$1 f="$WORK/$CASE"
  launch_file "$f.toml" "$d" '["--publish-every", "50", "--idle-timeout", "8"]' 0 4 3 \
    '["--time-limit", "10", "--lockstep-timeout", "10"]'
  local i pids=()
  for i in 0 2; do
    ip netns exec "$TAG-h$i" timeout $((120 * S)) "$PERCH" launch --config "$f.toml" --host h$i >"$f.h$i.log" 2>&1 &
    pids[$i]=$!
  done
  ip netns exec "$TAG-h1" timeout $((120 * S)) "$PERCH" launch --config "$f.toml" --host h1 >"$f.h1.log" 2>&1 &
  local first=$!
  wait_log "$f.h1.log" "twin twin0: episode 2 started" 60 || return
  sleep 0.3
  local twin_pid
  twin_pid=$(sed -n 's/.*twin0\/twin (pid \([0-9]*\)).*/\1/p' "$f.h1.log" | head -1)
  kill -9 "$twin_pid"
  wait $first
  local code=$? before
  before=$(grep -c "twin twin0: episode [0-9]* finished" "$f.h1.log")
  echo "  h1's twin (pid $twin_pid) killed in episode $((before + 1)), after $before; its launch exited with $code"
  ip netns exec "$TAG-h1" timeout $((120 * S)) "$PERCH" launch --config "$f.toml" --host h1 >"$f.h1b.log" 2>&1
  local again=$?
  wait "${pids[0]}"
  local trainer_rc=$?
  wait "${pids[2]}"
  local other_rc=$?
  expect_eq "exit codes: trainer host, other set, restarted set" "$trainer_rc $other_rc $again" "0 0 0"
  local t="$f.h0.log"
  expect_eq "episodes accepted ($before before the kill + 4 restarted + 3 of twin1)" \
    "$(report_field "$t" "episodes accepted")" $((before + 7))
  expect_eq "twin0 episodes" "$(ns_episodes "$t" twin0)" $((before + 4))
  expect_eq "twin1 episodes" "$(ns_episodes "$t" twin1)" 3
  expect_eq "partial episodes dropped" "$(report_field "$t" "partial episodes")" 1
  expect_eq "incomplete episodes" "$(report_field "$t" "incomplete episodes")" 0
  expect_eq "duplicate steps" "$(report_field "$t" duplicates)" 0
  expect_eq "twin0 steps = its finished episodes' (both runs)" "$(ns_steps "$t" twin0)" \
    "$(twin_steps twin0 "$f".h1.log "$f".h1b.log)"
  expect_eq "twin1 steps" "$(ns_steps "$t" twin1)" "$(twin_steps twin1 "$f".h2.log)"
  if grep -q "twin0 episode $((before + 1)) (source [0-9a-f]*) dropped after" "$t"; then
    echo "  ok: the trainer dropped twin0's episode $((before + 1)), the one killed"
  else
    fail "no drop of twin0's episode $((before + 1)) in the trainer's log"
  fi
}

# Case kill-trainer: the trainer run by hand (to kill it), discovery servers and sets by launch.
kill_trainer_case() {  # domain
  local d=$1 f="$WORK/$CASE" run="$WORK/kt_run"
  # Episodes of about 0.6 s wall: the killed trainer's lease (3 s) ends within a few, after which
  # the sets wait for the resumed one (what they fly meanwhile reaches it from their history).
  launch_file "$f.toml" "$d" "" 0 6 6 \
    '["--time-limit", "4", "--expect-trainers", "1", "--discovery-timeout", "'$((60 * S))'", "--lockstep-timeout", "10"]'
  local i pids=()
  for i in 0 1 2; do
    ip netns exec "$TAG-h$i" timeout $((150 * S)) "$PERCH" launch --config "$f.toml" --host h$i >"$f.h$i.log" 2>&1 &
    pids[$i]=$!
  done
  local dds=(--source dds --domain "$d" --publish-every 20 --idle-timeout 10)
  # Not through a function: $! must be the trainer itself (ip netns exec and env exec it).
  ip netns exec "$TAG-h0" env PERCH_DISCOVERY_SERVERS="$SERVERS" "$PERCH" train "${dds[@]}" --config "$CONFIG" \
    --out "$run" >"$f.trainer1.log" 2>&1 &
  local trainer=$!
  for ((i = 0; i < 600 * S; i++)); do
    [ -f "$run/checkpoints/latest" ] && [ "$(grep -c 'train --source dds: twin[01] episode' "$f.trainer1.log")" -ge 2 ] && break
    sleep 0.1
  done
  kill -9 $trainer
  wait $trainer 2>/dev/null
  if kill -0 $trainer 2>/dev/null || pgrep -f -- "--out $run" >/dev/null; then fail "the first trainer still runs"; fi
  local last_version
  last_version=$(grep -o 'weights version [0-9]* published' "$f.trainer1.log" | tail -1 | grep -o '[0-9]\+')
  echo "  trainer killed after $(grep -c 'train --source dds: twin[01] episode' "$f.trainer1.log") episodes, weights version ${last_version:-none} (as far as its log got)"
  ip netns exec "$TAG-h0" env PERCH_DISCOVERY_SERVERS="$SERVERS" timeout $((150 * S)) "$PERCH" train "${dds[@]}" \
    --resume "$run" >"$f.trainer2.log" 2>&1 &
  local resumed=$!
  # A policy that joins late (after the resume published) gets the newest weights.
  if wait_log "$f.trainer2.log" "weights version [0-9]* published" 60; then
    netns_exec "$TAG" 2 env PERCH_DISCOVERY_SERVERS="$SERVERS" timeout 4 "$PERCH" policy --ns late --domain "$d" \
      --weights "$WORK/init/final/actor.pnw" >"$f.late.log" 2>&1
  fi
  wait $resumed
  local resumed_rc=$?
  local set_rcs=()
  for i in 1 2; do
    wait "${pids[$i]}"
    set_rcs+=($?)
  done
  expect_eq "exit codes of the sets' hosts h1 h2" "${set_rcs[*]}" "0 0"
  kill "${pids[0]}" 2>/dev/null  # h0 ran only the discovery server
  wait "${pids[0]}" 2>/dev/null
  expect_eq "resumed trainer exit code" "$resumed_rc" 0
  expect_eq "twin0 episodes flown" "$(grep -c 'twin twin0: episode [0-9]* finished' "$f.h1.log")" 6
  expect_eq "twin1 episodes flown" "$(grep -c 'twin twin1: episode [0-9]* finished' "$f.h2.log")" 6
  local first_resumed
  first_resumed=$(grep -o 'weights version [0-9]* published' "$f.trainer2.log" | head -1 | grep -o '[0-9]\+')
  if [ -n "$first_resumed" ] && [ "$first_resumed" -gt "${last_version:-0}" ]; then
    echo "  ok: resumed weights versions go on ($first_resumed after ${last_version:-none})"
  else
    fail "resumed weights version ${first_resumed:-none} is not past the killed trainer's ${last_version:-none}"
  fi
  local late
  late=$(grep -o 'policy late: weights version [0-9]* accepted' "$f.late.log" 2>/dev/null | tail -1 | grep -o '[0-9]\+')
  if [ -n "$late" ] && [ -n "$first_resumed" ] && [ "$late" -ge "$first_resumed" ]; then
    echo "  ok: the late policy got version $late"
  else
    fail "the late policy got no resumed weights (${late:-none})"
  fi
  # Every episode learned from exactly once: the killed trainer's up to its checkpoint's cursor,
  # then the resumed trainer's, and no other.
  local ckpt state ns c
  ckpt=$(grep -o 'resumed [^ ]* at' "$f.trainer2.log" | head -1 | awk '{print $2}')
  state="$ckpt/state.json"
  [ -f "$state" ] || { fail "no checkpoint state ($state)"; return; }
  : >"$f.learned"
  for ns in twin0 twin1; do
    c=$(grep -o "\"$ns/[0-9a-f]*\": [0-9]*" "$state" | grep -o '[0-9]*$')
    c=${c:-0}  # no cursor: the checkpoint came before the set's first episode
    echo "  $ns: cursor $c in the checkpoint"
    grep -o "train --source dds: $ns episode [0-9]*" "$f.trainer1.log" | awk -v c="$c" '$6 <= c' >>"$f.learned"
    grep -o "train --source dds: $ns episode [0-9]*" "$f.trainer2.log" | awk -v c="$c" '$6 <= c {print "AGAIN", $0}' >>"$f.learned"
  done
  grep -o "train --source dds: twin[01] episode [0-9]*" "$f.trainer2.log" >>"$f.learned"
  expect_eq "episodes learned from twice" "$(sort "$f.learned" | uniq -d | wc -l) $(grep -c AGAIN "$f.learned")" "0 0"
  expect_eq "episodes learned from, of 12 flown" "$(grep -vc AGAIN "$f.learned")" 12
  echo "  resumed trainer skipped $(report_field "$f.trainer2.log" "already trained") re-delivered samples of episodes learned before"
}

n=0
for CASE in "${CASES[@]}"; do
  echo "== case $CASE"
  n=$((n + 1))
  case $CASE in
    basic) flight_case $((DOMAIN + n)) 0 ;;
    loss) flight_case $((DOMAIN + n)) 5 ;;
    kill-set) kill_set_case $((DOMAIN + n)) ;;
    kill-trainer) kill_trainer_case $((DOMAIN + n)) ;;
    *) fail "unknown case" ;;
  esac
done
if ((${#failures[@]})); then
  echo "cluster: ${#failures[@]} check(s) FAILED:"
  printf '  %s\n' "${failures[@]}"
  # The failed cases' logs: what went wrong in them (errors, warnings, exits), then their ends.
  for c in $(printf '%s\n' "${failures[@]}" | sed 's/:.*//' | sort -u); do
    for f in "$WORK/$c".*.log; do
      [ -f "$f" ] || continue
      echo "---- $f: errors, warnings and exits (first 40)"
      grep -E "\[(error|warning|critical)\]|exited with|failed|timeout" "$f" | head -n 40 | cut -c1-300
      echo "---- $f (last 15 lines)"
      tail -n 15 "$f" | cut -c1-300
    done
  done
  exit 1
fi
echo "cluster: every case passed (${CASES[*]})"
