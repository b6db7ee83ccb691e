#!/usr/bin/env bash
# The PX4 bridge against a PX4 stand-in on another DDS implementation (Eclipse Cyclone DDS with its
# default configuration, cyclone_px4_vehicle.c), in network namespaces this test makes and removes:
# nothing reaches the machine's own network.
#   1. one host (one namespace, loopback with multicast, as a companion computer running the
#      agent): the bridge with perch's DEFAULT participant profile;
#   2. two hosts (two namespaces joined by a veth pair, addresses of the test's own hosts): the
#      vehicle on one, the bridge with the documented companion profile (perch_participant_companion)
#      on the other.
# Each time the vehicle must receive the bridge's offboard heartbeat and a hold setpoint at its own
# position: discovery, type matching, QoS and CDR all worked across the two vendors.
# Usage: interop_test.sh PERCH CYCLONE_PEER WEIGHTS. Exit 77 (skipped) without network namespaces.
set -uo pipefail
PERCH=$1 PEER=$2 WEIGHTS=$3
DOMAIN=$((100 + $$ % 100))
TAG=perch$$
NS_A=${TAG}a NS_B=${TAG}b

if ! unshare -n true 2>/dev/null || ! ip netns add ${TAG}probe 2>/dev/null; then
  echo "SKIPPED: network namespaces are not available here (needs root: unshare -n, ip netns)"
  exit 77
fi
ip netns del ${TAG}probe
cleanup() {
  ip netns pids $NS_A 2>/dev/null | xargs -r kill 2>/dev/null
  ip netns pids $NS_B 2>/dev/null | xargs -r kill 2>/dev/null
  ip netns del $NS_A 2>/dev/null
  ip netns del $NS_B 2>/dev/null
}
trap cleanup EXIT

# Runs the bridge and a policy participant (whose setpoint writer the bridge needs before it sends
# a heartbeat) in the background of the current namespace.
start_perch_side() {
  "$PERCH" px4-bridge --domain $DOMAIN --ns iop > "$1.bridge.log" 2>&1 &
  "$PERCH" policy --domain $DOMAIN --ns iop --clock realtime --weights "$WEIGHTS" > "$1.policy.log" 2>&1 &
}
export -f start_perch_side
export PERCH WEIGHTS DOMAIN
LOG=$(mktemp -d)

echo "== 1. one host, perch's default profile =="
unshare -n bash -c "
  ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || exit 3
  start_perch_side $LOG/one
  timeout 40 '$PEER' $DOMAIN 12 10; rc=\$?
  kill \$(jobs -p) 2>/dev/null; wait
  exit \$rc"
one=$?
grep -h "offboard heartbeat\|stopped:" $LOG/one.bridge.log

echo "== 2. two hosts over a veth pair, perch_participant_companion =="
ip netns add $NS_A && ip netns add $NS_B || exit 3
ip link add ${TAG}va type veth peer name ${TAG}vb || exit 3
ip link set ${TAG}va netns $NS_A && ip link set ${TAG}vb netns $NS_B || exit 3
for ns in $NS_A $NS_B; do ip -n $ns link set lo up; done
ip -n $NS_A addr add 10.231.77.1/24 dev ${TAG}va && ip -n $NS_A link set ${TAG}va up multicast on
ip -n $NS_B addr add 10.231.77.2/24 dev ${TAG}vb && ip -n $NS_B link set ${TAG}vb up multicast on
ip -n $NS_A route add 224.0.0.0/4 dev ${TAG}va
ip -n $NS_B route add 224.0.0.0/4 dev ${TAG}vb
ip netns exec $NS_B env PERCH_DDS_PROFILE=perch_participant_companion bash -c "start_perch_side $LOG/two; sleep 50" &
ip netns exec $NS_A timeout 40 "$PEER" $DOMAIN 12 10
two=$?
grep -h "offboard heartbeat\|stopped:" $LOG/two.bridge.log 2>/dev/null
echo "interop: one host (default profile) $([ $one -eq 0 ] && echo passed || echo "FAILED ($one)"), two hosts (companion profile) $([ $two -eq 0 ] && echo passed || echo "FAILED ($two)")"
rm -rf "$LOG"
[ $one -eq 0 ] && [ $two -eq 0 ]
