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
. "$(dirname "$0")/server_run_by_hand.sh"
main() {
  local BIN D RUNS O server run world chaser t missed=0 seen=0 broken=0 i
  BIN=$(cd "${1:-build/release/bin}" && pwd)
  D=${2:-170}
  RUNS=${3:-3}
  need_server_tool || return 1
  for ((i = 0; i < RUNS; i++, D++)); do
    O=$(mktemp -d /tmp/pursuit-missed-end.XXXXXX)
    start_server_run "$BIN" "$D" "$O" 1000000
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
  clean_server_files "$BIN"
  echo "missed $missed, seen $seen, failed to set up $broken"
  [ "$broken" -eq 0 ]
}
main "$@"
