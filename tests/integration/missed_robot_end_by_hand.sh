#!/bin/bash
# By hand, not in the suite: a world that misses a robot's end under a Fast DDS discovery server
# (docs/failures.md, "The watch"). A distributed `pursuit run` over a local discovery server
# (fast-discovery-server, Debian's fastdds-tools), UDP only; the world, the escapee and chasers 1
# and 2 are frozen (SIGSTOP) together until chaser 3 says the server dropped the world (it then
# saves and ends, and pursuit run restarts it), and resumed 1.5 s later. The frozen ones were
# dropped by the server when chaser 3 ended, so discovery never tells them of that end.
#
#   tests/integration/missed_robot_end_by_hand.sh [BIN_DIR] [FIRST_DOMAIN] [RUNS]
#
# One line per run: "seen" if the world logged the watch's line for pursuit/action/3 and took
# chaser 3 for lost, "missed" if not. SETS adds flags to pursuit run (SETS="--set bus.watch=false":
# the participant lease alone); KEEP=1 keeps the logs of every run. Exits with 1 if a run failed
# to set up. (The body is one function, read whole before it runs.)
set -u
. "$(dirname "$0")/server_run_by_hand.sh"
main() {
  local BIN D RUNS O server run world others t missed=0 seen=0 broken=0 i
  BIN=$(cd "${1:-build/release/bin}" && pwd)
  D=${2:-190}
  RUNS=${3:-3}
  need_server_tool || return 1
  for ((i = 0; i < RUNS; i++, D++)); do
    O=$(mktemp -d /tmp/pursuit-missed-robot-end.XXXXXX)
    start_server_run "$BIN" "$D" "$O" 60 --set bus.transport=udp
    world=$(pgrep -f "pursuit-world .*--out $O/run( |$)")
    others="$world $(pgrep -f "pursuit-escapee .*$O/run/config.toml") $(pgrep -f "pursuit-chaser --id [12] .*$O/run/config.toml" | tr '\n' ' ')"
    if [ -z "$world" ] || [ "$(echo $others | wc -w)" -ne 4 ]; then
      echo "domain $D: not every process found (see $O)"; broken=$((broken + 1))
      kill "$run" "$server" 2> /dev/null; wait; continue
    fi
    kill -STOP $others
    for t in $(seq 1 200); do grep -q "the world was lost" "$O/run/chaser.3.log" && break; sleep 0.05; done
    sleep 1.5
    kill -CONT $others
    # The world holds the run while chaser 3 is lost, and takes its restart back: bounded anyway.
    timeout 120 tail --pid="$run" -f /dev/null || kill "$run" 2> /dev/null
    kill "$server" 2> /dev/null; wait
    if grep -q "writers of pursuit/action/3: their participant asserted no liveliness" "$O/run/world.log" &&
       grep -q "chaser 3 lost" "$O/run/world.log"; then
      echo "domain $D: seen"; seen=$((seen + 1))
    else
      echo "domain $D: missed (the world's log: $O/run/world.log)"; missed=$((missed + 1))
      continue
    fi
    if [ -n "${KEEP:-}" ]; then echo "  logs: $O"; else rm -rf "$O"; fi
  done
  clean_server_files "$BIN"
  echo "missed $missed, seen $seen, failed to set up $broken"
  [ "$broken" -eq 0 ]
}
main "$@"
