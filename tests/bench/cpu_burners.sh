# CPU burners for the starved-CPU benchmarks (realtime_starved_bench.sh, realtime_starved_px4_bench.sh):
# source it, then `burn CPU [CPU...]` starts one busy loop pinned to each CPU given (a CPU given twice
# gets two) and `stop_burners` kills every one started.
BURNERS=()
stop_burners() {
  ((${#BURNERS[@]})) && kill "${BURNERS[@]}" 2>/dev/null || true
  BURNERS=()
}
burn() {
  for cpu in "$@"; do
    taskset -c "$cpu" bash -c 'while :; do :; done' &
    BURNERS+=($!)
  done
}
