# Sourced by the by-hand scripts beside it (missed_world_end_by_hand.sh, missed_robot_end_by_hand.sh):
# a distributed `pursuit run` over a local discovery server of its own (fast-discovery-server,
# Debian's fastdds-tools), on 127.0.0.1 and port 11811 + domain.

# need_server_tool: fails with the package to install when fast-discovery-server is missing.
need_server_tool() {
  command -v fast-discovery-server > /dev/null || { echo "fast-discovery-server: not found (apt install fastdds-tools)"; return 1; }
}

# start_server_run BIN DOMAIN DIR ROUNDS [FLAG...]: starts the server and the run (its folder DIR/run,
# its output DIR/run.txt, seed 9, 80-cycle rounds, the FLAGs and $SETS added), sets `server` and
# `run` to their pids, and waits (at most 20 s) for the run's third round to end.
start_server_run() {
  local bin=$1 domain=$2 dir=$3 rounds=$4 port=$((11811 + $2)) t
  shift 4
  fast-discovery-server -i 0 -l 127.0.0.1 -p "$port" > "$dir/server.log" 2>&1 &
  server=$!
  "$bin/pursuit" run --mode distributed --rounds "$rounds" --seed 9 --eval-rounds 0 --set world.max_cycles=80 \
    --fresh --no-plot --no-progress --set bus.discovery=server --set "bus.server=\"127.0.0.1:$port\"" \
    --out "$dir/run" --qtable-dir "$dir/run/q" --domain "$domain" "$@" ${SETS:-} > "$dir/run.txt" 2>&1 &
  run=$!
  for t in $(seq 1 200); do
    [ -f "$dir/run/rounds.csv" ] && [ "$(wc -l < "$dir/run/rounds.csv")" -ge 4 ] && return 0
    sleep 0.1
  done
}

# clean_server_files BIN: the servers, stopped after each run, leave their own port files (domain
# 0), and held the runs' mapped when pursuit run cleaned up: what no live process holds goes.
clean_server_files() {
  "$1/pursuit" shm-clean > /dev/null
}
