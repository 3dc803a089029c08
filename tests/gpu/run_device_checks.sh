#!/usr/bin/env bash
# The CUDA backend's device checks, in one run on a GPU machine (one H100: < 6 minutes
# expected; every step has a 540 s guard). Run from anywhere; writes logs, JSON and a summary to
# $OUT (default ./gpu_checks_out):
#   1. configure + build with -DSEGFLOW_CUDA=ON (build-gpu/, all cores). Where that machine lacks
#      the project's libraries (SUNDIALS, HDF5, FFTW, toml++, CLI11, Catch2: the workplace's 'cuda'
#      image has none of them and no network), the script falls back to tests/gpu/bundle/, binaries
#      built with nvcc from this same tree plus their shared libraries (tests/gpu/make_bundle.sh,
#      run on the development machine; carry tests/gpu/bundle). The summary says which was used.
#   2. the [gpu] tests: CPU vs GPU forces and torques (max relative difference <= 1e-12) and a
#      1 000-step trajectory (no faster separation than the CPU's one-ulp perturbation x 100) on a
#      random bidisperse packing, and the quick shear cell's F_hat on CPU and GPU within error
#      bars; then the same engine's host-emulation tests [backend] for reference.
#   3. segflow bench dem --device gpu --json on the paper bed (cases/shear_cell_paper.toml): ~44 000 particles at R = 2
#      (with the 2-thread CPU timed from the same GPU-prepared state, for the speed-up) and
#      ~140 000 at R = 3. Target: >= 300 M particle-steps/s at ~50 000 particles on one H100.
set -u -o pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${OUT:-$PWD/gpu_checks_out}
mkdir -p "$OUT"
GUARD=540
SUMMARY=$OUT/summary.txt
: > "$SUMMARY"
say() { echo "$*" | tee -a "$SUMMARY"; }
# step NAME LOG CMD...: runs CMD under the guard, its output appended to $OUT/LOG.log; returns its
# status. (At most 8 files come back from a device run: summary, build, two test logs, two bench
# logs, two JSON.)
step() {
  local name=$1 log=$2
  shift 2
  local t0=$SECONDS
  say "== $name: $*"
  echo "== $name: $*" >> "$OUT/$log.log"
  timeout -k 10 "$GUARD" "$@" >> "$OUT/$log.log" 2>&1
  local rc=$?
  say "   $name: exit $rc after $((SECONDS - t0)) s$([ $rc -eq 124 ] && echo ' (guard timeout)')"
  return $rc
}

say "segflow device checks, $(date -u +%FT%TZ), tree $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?')$(git -C "$ROOT" diff --quiet 2>/dev/null || echo ' + local changes')"
nvidia-smi >> "$SUMMARY" 2>&1 || say "nvidia-smi failed (no driver?)"
say "GPU: $(nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader 2>/dev/null || echo none)"
say "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"

BIN=""
RUN=()  # prefix of every segflow command: the bundle's library path, for those commands only
JOBS=$(nproc)
if step configure build cmake -S "$ROOT" -B "$ROOT/build-gpu" -DCMAKE_BUILD_TYPE=Release -DSEGFLOW_CUDA=ON &&
   step build build cmake --build "$ROOT/build-gpu" -j "$JOBS" --target segflow segflow_dem_tests; then
  BIN=$ROOT/build-gpu/bin
  say "binaries: built here ($BIN)"
elif [ -x "$ROOT/tests/gpu/bundle/bin/segflow_dem_tests" ]; then
  BIN=$ROOT/tests/gpu/bundle/bin
  RUN=(env "LD_LIBRARY_PATH=$ROOT/tests/gpu/bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}")
  say "binaries: the configure/build here failed (see build.log); using the prebuilt bundle"
  say "          $(cat "$ROOT/tests/gpu/bundle/SOURCE" 2>/dev/null || echo '(no SOURCE note)')"
else
  say "FAILED: no build and no tests/gpu/bundle (run tests/gpu/make_bundle.sh on the development machine and carry it)"
  exit 1
fi

status=0
step gpu_tests gpu_tests "${RUN[@]}" "$BIN/segflow_dem_tests" "[gpu]" --durations yes --success || status=1
grep -E "CUDA device:|SKIPPED|quick shear cell:|refresh: force|one step: force|after 1000 steps|test cases|assertions" \
  "$OUT/gpu_tests.log" | sort -u | tee -a "$SUMMARY"
grep -q "SKIPPED: no CUDA device" "$OUT/gpu_tests.log" && { say "FAILED: the tests saw no CUDA device"; status=1; }
step backend_emulation_tests backend_tests "${RUN[@]}" "$BIN/segflow_dem_tests" "[backend]" --durations yes || status=1

step bench_paper_R2 bench_paper_R2 "${RUN[@]}" "$BIN/segflow" bench dem --device gpu --bed paper --cases "$ROOT/cases" --size-ratio 2 --settle 0.1 --warmup 2000 \
  --steps 5000 --cpu-steps 200 --threads 2 --json || status=1
step bench_paper_R3 bench_paper_R3 "${RUN[@]}" "$BIN/segflow" bench dem --device gpu --bed paper --cases "$ROOT/cases" --size-ratio 3 --settle 0.1 --warmup 1000 \
  --steps 3000 --json || status=1
for r in R2 R3; do
  grep '^{' "$OUT/bench_paper_$r.log" > "$OUT/bench_paper_$r.json" 2>/dev/null
  [ -s "$OUT/bench_paper_$r.json" ] && say "bench $r: $(cat "$OUT/bench_paper_$r.json")"
done
# The headline numbers (python3 is on the GPU image; the JSON is kept either way).
python3 - "$OUT" <<'EOF' 2>/dev/null | tee -a "$SUMMARY"
import json, sys, os
out = sys.argv[1]
for r in ("R2", "R3"):
    p = os.path.join(out, f"bench_paper_{r}.json")
    if not os.path.exists(p) or os.path.getsize(p) == 0:
        continue
    runs = json.load(open(p))["runs"]
    gpu = [x for x in runs if x["device"] == "gpu"]
    cpu = [x for x in runs if x["device"] == "cpu"]
    for g in gpu:
        line = f"{r}: {g['particles']} particles, GPU {g['particle_steps_per_s'] / 1e6:.1f} M particle-steps/s"
        line += f" ({g['bytes_per_particle']:.0f} device bytes/particle)"
        for c in cpu:
            line += f"; CPU {c['threads']} threads {c['particle_steps_per_s'] / 1e6:.2f} M/s, speed-up {g['particle_steps_per_s'] / c['particle_steps_per_s']:.0f}x"
        if r == "R2":
            line += "  [target 300 M: " + ("met" if g["particle_steps_per_s"] >= 3e8 else "NOT met") + "]"
        print(line)
EOF
say "device checks: $([ $status -eq 0 ] && echo 'all steps passed' || echo 'SOME STEPS FAILED') ($SECONDS s in all)"
exit $status
