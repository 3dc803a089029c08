#!/bin/bash
# Interleaved DEM throughput of several segflow binaries in one sitting (a shared machine drifts
# between runs, so binaries alternate round by round; compare medians).
#   scripts/bench_dem_interleaved.sh OUT_DIR ROUNDS NAME=BINARY... [-- BENCH_ARGS...]
# writes OUT_DIR/NAME_rK.json (`segflow bench dem --json`) for each round K and binary; finished
# runs are kept, so an interrupted study resumes. Example:
#   scripts/bench_dem_interleaved.sh /tmp/bench 5 before=/tmp/segflow.old now=build/bin/segflow
set -euo pipefail
out=$1 rounds=$2
shift 2
bins=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do bins+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
mkdir -p "$out"
for ((r = 1; r <= rounds; r++)); do
  for nb in "${bins[@]}"; do
    name=${nb%%=*} bin=${nb#*=}
    f=$out/${name}_r$r.json
    [ -s "$f" ] && continue
    "$bin" bench dem --json "$@" > "$f.tmp"
    mv "$f.tmp" "$f"
    echo "round $r $name: $(grep -o '"particle_steps_per_s": [0-9.e+]*' "$f" | tr '\n' ' ')"
  done
done
