#!/bin/bash
# Interleaved benchmarks of several segflow binaries in one sitting (a shared machine drifts
# between runs, so binaries alternate round by round; compare medians).
#   scripts/bench_interleaved.sh dem|continuum OUT_DIR ROUNDS NAME=BINARY... [-- BENCH_ARGS...]
# dem: `segflow bench dem --json` (particle-steps per second); continuum: `segflow bench continuum
# --targets --json` (the shipped scenes' steady solves, best of three each). Writes
# OUT_DIR/NAME_rK.json for each round K and binary; finished runs are kept, so an interrupted
# study resumes. Summaries: scripts/summarize_bench_dem.py, scripts/summarize_bench_continuum.py.
# Example:
#   scripts/bench_interleaved.sh dem /tmp/bench 5 before=/tmp/segflow.old now=build/bin/segflow
set -euo pipefail
kind=$1 out=$2 rounds=$3
shift 3
case $kind in
  dem) args=(bench dem --json) ;;
  continuum) args=(bench continuum --targets --json) ;;
  *) echo "bench_interleaved.sh: the first argument is dem or continuum (got '$kind')" >&2; exit 2 ;;
esac
bins=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do bins+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
mkdir -p "$out"
for ((r = 1; r <= rounds; r++)); do
  for nb in "${bins[@]}"; do
    name=${nb%%=*} bin=${nb#*=}
    f=$out/${name}_r$r.json
    [ -s "$f" ] && continue
    if [ "$kind" = continuum ]; then
      "$bin" "${args[@]}" -o "$out/work_$name" "$@" > "$f.tmp"
      echo "round $r $name: $(grep -o '"scene": "[a-z0-9_]*"\|"seconds": [0-9.e+-]*' "$f.tmp" | cut -d' ' -f2 | paste -sd' ')"
    else
      "$bin" "${args[@]}" "$@" > "$f.tmp"
      echo "round $r $name: $(grep -o '"particle_steps_per_s": [0-9.e+]*' "$f.tmp" | tr '\n' ' ')"
    fi
    mv "$f.tmp" "$f"
  done
done
