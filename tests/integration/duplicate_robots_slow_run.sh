#!/bin/bash
# By hand, not in the suite: the check that a run keeps its speed after a duplicate robot was told to
# leave (docs/failures.md, "A run slowed after duplicates left"; before DdsBus trimmed its reliable
# per-robot writers' histories, 7 of 10 runs over UDP slowed to 19-78 cycles/s). World, chasers 1-3 and the
# escapee started by hand on one domain (the default transport); 4 s in, a second chaser 2 and a
# second escapee, which the world tells to leave. Each run is 150 rounds of 100 cycles
# (run.sleep_ms=5): about 87 s and 174 cycles/s when healthy. With NODUP=1 the duplicates are not
# started (the control). EXTRA="--set bus.transport=udp" adds its arguments to every process.
#
#   tests/integration/duplicate_robots_slow_run.sh [BIN_DIR] [FIRST_DOMAIN] [RUNS]
#
# One line per run: its domain, cycles/s, rounds and error; a run is cut off after 300 s. A run is
# slow below MIN_RATE cycles/s (default 150); the script exits with 1 if any run was slow or short.
# (The body is one function, read whole before it runs: editing the file meanwhile cannot derail it.)
set -u
main() {
  local BIN D RUNS O world slow=0 i id
  BIN=$(cd "${1:-build/release/bin}" && pwd)
  D=${2:-150}
  RUNS=${3:-3}
  read -r -a extra <<< "${EXTRA:-}"
  for ((i = 0; i < RUNS; i++, D++)); do
    O=$(mktemp -d /tmp/pursuit-dup-slow.XXXXXX)
    timeout 300 "$BIN/pursuit-world" --domain "$D" --out "$O" --set run.rounds=150 --set run.eval_rounds=0 \
      --set run.sleep_ms=5 --set world.max_cycles=100 "${extra[@]}" > "$O/world.out" 2>&1 &
    world=$!
    for id in 1 2 3; do
      timeout 300 "$BIN/pursuit-chaser" --id "$id" --domain "$D" --qtable-dir "$O/q$id" "${extra[@]}" > "$O/chaser$id.out" 2>&1 &
    done
    timeout 300 "$BIN/pursuit-escapee" --domain "$D" "${extra[@]}" > "$O/escapee.out" 2>&1 &
    sleep 4
    if [ -z "${NODUP:-}" ]; then
      timeout 300 "$BIN/pursuit-chaser" --id 2 --domain "$D" --qtable-dir "$O/qdup" "${extra[@]}" > "$O/chaser2.dup.out" 2>&1 &
      timeout 300 "$BIN/pursuit-escapee" --domain "$D" "${extra[@]}" > "$O/escapee.dup.out" 2>&1 &
    fi
    wait "$world"
    wait
    python3 - "$O" "$D" "${MIN_RATE:-150}" <<'PY' || slow=$((slow + 1))
import json, sys
try:
    s = json.load(open(sys.argv[1] + "/summary.json"))
except (OSError, ValueError) as e:
    print(f"domain {sys.argv[2]}: no summary ({e}; {sys.argv[1]})")
    sys.exit(1)
rate, rounds = s.get("cycles_per_second", 0), s.get("rounds", 0)
verdict = "slow" if rate < float(sys.argv[3]) else "short" if rounds < 150 else "healthy"
print(f"domain {sys.argv[2]}: {verdict}, {rate:.0f} cycles/s, {rounds} rounds, "
      f"{s.get('wall_seconds', 0):.0f} s {s.get('error', '')} ({sys.argv[1]})")
sys.exit(0 if verdict == "healthy" else 1)
PY
  done
  echo "slow or short: $slow of $RUNS"
  [ "$slow" -eq 0 ]
}
main "$@"
exit
