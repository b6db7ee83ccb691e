#!/usr/bin/env bash
# Hosts as network namespaces (issue 18): N namespaces ("hosts") joined by veth pairs to a bridge
# that lives in a namespace of its own (the "switch"), so nothing is added to the machine's own
# network namespace and no traffic leaves these namespaces. Addresses are the test's own hosts,
# 10.231.78.10 + i/24 (h0 = .10, h1 = .11, …), with multicast routed on each host's link.
# Faults: packet loss on a host's input with nftables (`numgen random mod 100 < P drop`; these
# kernels have no netem qdisc).
#
#   netns.sh up TAG N          make TAG-sw and TAG-h0 .. TAG-h(N-1)
#   netns.sh loss TAG I P      drop P % of the packets host I receives (0: remove the rule)
#   netns.sh down TAG          kill what runs in them and remove them all (also after a failure)
#   netns.sh probe             exit 0 if namespaces, bridges, nft and ping work here (root), else 77
# Sourced (`. netns.sh`), it defines the same as functions: netns_up, netns_loss, netns_down,
# netns_probe, netns_ip I (a host's address) and netns_exec TAG I CMD… (run in host I).
set -uo pipefail

netns_ip() { echo "10.231.78.$((10 + $1))"; }

netns_probe() {
  local t="perchprobe$$"
  if [ "$(id -u)" -ne 0 ] || ! ip netns add "$t" 2>/dev/null; then return 77; fi
  local ok=0
  ip -n "$t" link add br0 type bridge 2>/dev/null || ok=77
  command -v nft >/dev/null && command -v ping >/dev/null || ok=77
  ip netns del "$t" 2>/dev/null
  return $ok
}

netns_down() {
  local tag=$1 ns
  for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep "^${tag}-" || true); do
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -9 2>/dev/null
    ip netns del "$ns" 2>/dev/null
  done
  return 0
}

netns_up() {
  local tag=$1 n=$2 i sw="$1-sw"
  netns_down "$tag"
  ip netns add "$sw" || return 1
  ip -n "$sw" link set lo up
  ip -n "$sw" link add br0 type bridge || return 1
  ip -n "$sw" link set br0 up
  for ((i = 0; i < n; i++)); do
    local h="$tag-h$i"
    ip netns add "$h" || return 1
    ip -n "$h" link set lo up
    # The pair is born in the host's namespace; one end moves to the switch.
    ip -n "$h" link add eth0 type veth peer name "p$i" || return 1
    ip -n "$h" link set "p$i" netns "$sw" || return 1
    ip -n "$sw" link set "p$i" master br0 up || return 1
    ip -n "$h" addr add "$(netns_ip "$i")/24" dev eth0 || return 1
    ip -n "$h" link set eth0 up multicast on || return 1
    ip -n "$h" route add 224.0.0.0/4 dev eth0 || return 1
  done
  # Links come up within a moment; wait (bounded) until host 0 reaches the last host.
  for ((i = 0; i < 50; i++)); do
    ip netns exec "$tag-h0" ping -c1 -W1 "$(netns_ip $((n - 1)))" >/dev/null 2>&1 && return 0
    sleep 0.1
  done
  echo "netns: host 0 cannot reach host $((n - 1))" >&2
  return 1
}

netns_loss() {
  local tag=$1 i=$2 p=$3 h="$1-h$2"
  ip netns exec "$h" nft delete table inet perch_loss 2>/dev/null
  [ "$p" -eq 0 ] && return 0
  ip netns exec "$h" nft -f - <<NFT || return 1
table inet perch_loss {
  chain input {
    type filter hook input priority 0; policy accept;
    iifname "eth0" numgen random mod 100 < $p counter drop
  }
}
NFT
}

netns_exec() {
  local tag=$1 i=$2
  shift 2
  ip netns exec "$tag-h$i" "$@"
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  case "${1:-}" in
    up) netns_up "$2" "$3" ;;
    loss) netns_loss "$2" "$3" "$4" ;;
    down) netns_down "$2" ;;
    probe) netns_probe ;;
    *) sed -n '2,14p' "$0"; exit 2 ;;
  esac
fi
