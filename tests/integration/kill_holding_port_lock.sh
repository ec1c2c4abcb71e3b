#!/bin/bash
# By hand, not in the suite: the world-side wedge of docs/failures.md ("Shared memory after a process
# dies"), made to happen every time. A distributed run on the default transport; chaser 2 is
# stopped by gdb right after it took the mutex of one of the world's Fast DDS shared-memory ports
# (pthread_mutex_timedlock returned 0 on an address inside that port's segment), and is killed
# there with SIGKILL. The run must still complete.
#
#   tests/integration/kill_holding_port_lock.sh [BIN_DIR] [OUT_DIR] [RUNS]
#
# Needs gdb and the right to attach to a process (root, or kernel.yama.ptrace_scope=0).
# Defaults: build/release/bin, a fresh folder under /tmp, 3 runs. One line per run; exit 1 if a run
# did not complete or the kill never landed inside the lock.
set -u
BIN=${1:-build/release/bin}
OUT=${2:-$(mktemp -d /tmp/pursuit-port-lock.XXXXXX)}
RUNS=${3:-3}
BIN=$(cd "$BIN" && pwd)
command -v gdb >/dev/null || { echo "gdb is missing: apt-get install gdb" >&2; exit 2; }
mkdir -p "$OUT"
failed=0

# The port segments (/dev/shm/fastrtps_port<P>) whose _el lock file process $1 holds (flock).
owned_ports() {
  local el ino
  for el in /dev/shm/fastrtps_port*_el; do
    [ -e "$el" ] || continue
    ino=$(stat -c %i "$el")
    grep -qE "FLOCK +ADVISORY +WRITE +$1 +[0-9a-f:]+:$ino " /proc/locks && echo "${el%_el}"
  done
}

# A gdb condition: the mutex argument ($rdi) lies in one of process $1's mappings of the files given.
inside_mappings() {
  local pid=$1 cond="" range path p
  shift
  for p in "$@"; do
    while read -r range _ _ _ _ path; do
      [ "$path" = "$p" ] || continue
      cond="${cond:+$cond || }(\$rdi >= 0x${range%-*} && \$rdi < 0x${range#*-})"
    done <"/proc/$pid/maps"
  done
  echo "$cond"
}

for i in $(seq 1 "$RUNS"); do
  dir=$OUT/run$i
  mkdir -p "$OUT/cwd$i"
  (cd "$OUT/cwd$i" && exec "$BIN/pursuit" run --rounds 100 --set run.sleep_ms=2 --set world.max_cycles=60 \
     --seed "$i" --fresh --out "$dir") >"$OUT/run$i.log" 2>&1 &
  run=$!
  world="" chaser=""
  for _ in $(seq 1 100); do  # up to 20 s for the run's first rounds
    world=$(pgrep -f "pursuit-world --config $dir/" || true)
    chaser=$(pgrep -f "pursuit-chaser --id 2 --config $dir/" || true)
    [ -n "$world" ] && [ -n "$chaser" ] && grep -q "round [1-9]" "$OUT/run$i.log" && break
    sleep 0.2
  done
  mapfile -t ports < <(owned_ports "$world")
  cond=$(inside_mappings "$chaser" "${ports[@]}")
  held=0
  if [ -n "$cond" ]; then
    timeout 60 gdb -q -batch -p "$chaser" -ex "break pthread_mutex_timedlock if $cond" -ex continue \
      -ex finish -ex kill >"$OUT/gdb$i.log" 2>&1
    grep -q 'Value returned is $1 = 0' "$OUT/gdb$i.log" && held=1
  fi
  wait "$run"
  rc=$?
  lost=$(grep -c "lost at round" "$dir/world.log" 2>/dev/null)
  echo "run $i: kill inside the world's port lock: $held; robots lost: $lost; pursuit run exit $rc;" \
       "$(grep -c '' "$dir/rounds.csv" 2>/dev/null) lines in rounds.csv"
  if [ "$held" != 1 ] || [ "$rc" != 0 ]; then failed=1; fi
done
echo "folders: $OUT"
exit $failed
