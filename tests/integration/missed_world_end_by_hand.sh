#!/bin/bash
# By hand, not in the suite: a robot that never sees its world end under a Fast DDS discovery
# server (docs/failures.md, "A robot that never saw its world end"). A distributed `pursuit run`
# over a local discovery server (fast-discovery-server, Debian's fastdds-tools); chaser 3 is frozen
# (SIGSTOP) until a teammate says the server dropped it, the world is killed, and once the escapee
# has seen that, chaser 3 is resumed. With FREEZE=0 nothing is frozen: the world is only killed.
#
#   tests/integration/missed_world_end_by_hand.sh [BIN_DIR] [FIRST_DOMAIN] [RUNS]
#
# One line per run: "missed" if chaser 3 never logged that the world was lost (pursuit run then
# stops it 15 s after the world, the bound every robot gets), "seen" if it did; only chaser 3 is
# looked at, also with FREEZE=0. KEEP=1 keeps the logs of a run that saw the end too; SETS adds
# flags to pursuit run (SETS="--set bus.watch=false": the participant lease alone, as before the
# watch). Exits with 1 if a run failed to set up. (The body is one function, read whole before it runs.)
set -u
main() {
  local BIN D RUNS O port server run world chaser t missed=0 seen=0 broken=0 i
  BIN=$(cd "${1:-build/release/bin}" && pwd)
  D=${2:-170}
  RUNS=${3:-3}
  command -v fast-discovery-server > /dev/null || { echo "fast-discovery-server: not found (apt install fastdds-tools)"; return 1; }
  for ((i = 0; i < RUNS; i++, D++)); do
    O=$(mktemp -d /tmp/pursuit-missed-end.XXXXXX)
    port=$((11811 + D))
    fast-discovery-server -i 0 -l 127.0.0.1 -p "$port" > "$O/server.log" 2>&1 &
    server=$!
    "$BIN/pursuit" run --mode distributed --rounds 1000000 --seed 9 --eval-rounds 0 --set world.max_cycles=80 \
      --fresh --no-plot --no-progress --set bus.discovery=server --set "bus.server=\"127.0.0.1:$port\"" \
      --out "$O/run" --qtable-dir "$O/run/q" --domain "$D" ${SETS:-} > "$O/run.txt" 2>&1 &
    run=$!
    for t in $(seq 1 200); do
      [ -f "$O/run/rounds.csv" ] && [ "$(wc -l < "$O/run/rounds.csv")" -ge 4 ] && break
      sleep 0.1
    done
    world=$(pgrep -f "pursuit-world .*--out $O/run( |$)")
    chaser=$(pgrep -f "pursuit-chaser --id 3 .*$O/run/config.toml")
    if [ -z "$world" ] || [ -z "$chaser" ]; then
      echo "domain $D: no world or chaser 3 (see $O)"; broken=$((broken + 1))
      kill "$run" "$server" 2> /dev/null; wait; continue
    fi
    if [ "${FREEZE:-1}" != 0 ]; then
      kill -STOP "$chaser"
      for t in $(seq 1 200); do grep -q "teammate 3 lost" "$O"/run/chaser.[12].log && break; sleep 0.05; done
    fi
    kill -9 "$world"
    for t in $(seq 1 200); do grep -q "the world was lost" "$O/run/escapee.log" && break; sleep 0.05; done
    kill -CONT "$chaser"
    wait "$run"
    kill "$server"; wait
    if grep -q "the world was lost" "$O/run/chaser.3.log"; then
      echo "domain $D: seen"; seen=$((seen + 1)); [ -n "${KEEP:-}" ] && echo "  logs: $O" || rm -rf "$O"
    else
      echo "domain $D: missed (chaser 3's log: $O/run/chaser.3.log)"; missed=$((missed + 1))
    fi
  done
  # The server, stopped after each run, held the run's port files mapped when pursuit run cleaned
  # up, and leaves its own (domain 0): what no live process holds goes.
  "$BIN/pursuit" shm-clean > /dev/null
  echo "missed $missed, seen $seen, failed to set up $broken"
  [ "$broken" -eq 0 ]
}
main "$@"
