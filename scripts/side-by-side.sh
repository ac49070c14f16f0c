#!/bin/bash
# Usage: scripts/side-by-side.sh OLD_BINARY [NEW_BINARY] [RUNS]
# Times sweeps/bench_step_256.toml (issue 9's benchmark) with two rotorsweep builds, runs
# alternating: CPU f64 on 2 threads and on 1, and the GPU (f32) when an adapter exists.
# Prints wall and user seconds (/usr/bin/time); docs/PERFORMANCE.md records the results.
set -euo pipefail
OLD=${1:?usage: scripts/side-by-side.sh OLD_BINARY [NEW_BINARY] [RUNS]}
NEW=${2:-target/release/rotorsweep}
RUNS=${3:-3}
SWEEP=$(cd "$(dirname "$0")/.." && pwd)/sweeps/bench_step_256.toml
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
uptime
for i in $(seq "$RUNS"); do
  for b in "$OLD" "$NEW"; do
    for mode in "cpu 2" "cpu 1" "gpu"; do
      set -- $mode
      if [ "$1" = cpu ]; then args=(--backend cpu --threads "$2"); else args=(--backend gpu --precision f32); fi
      rm -rf "$TMP/out"
      /usr/bin/time -f "$b $mode: %e s wall %U s user" "$b" sweep "$SWEEP" "${args[@]}" --out "$TMP/out" --quiet \
        || echo "$b $mode: failed (no GPU adapter?)"
    done
  done
done 2>&1
uptime
