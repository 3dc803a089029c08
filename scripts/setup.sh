#!/usr/bin/env bash
# segflow set-up: installs the Debian 12 packages that are missing, builds (Release), then
#   main      runs the main job (segflow pipeline: quick DEM calibration, the 1D chute with every
#             closure, the continuum cost benchmark, the report) and prints the report's path;
#             extra arguments go to it (e.g. `main --no-dem`: built-in closure, under a minute)
#   test      runs the whole test suite (CTest)
#   sanitize  builds the tests with AddressSanitizer + UndefinedBehaviorSanitizer and runs them
#   build     only installs and builds
# Idempotent: a second run installs nothing and rebuilds only what changed.
set -euo pipefail
mode=${1:-build}
cd "$(dirname "$0")/.."
root=$(pwd)

packages=(cmake g++ make pkg-config git libsundials-dev libsuitesparse-dev libeigen3-dev libfftw3-dev
          libhdf5-dev hdf5-tools catch2 libtomlplusplus-dev libcli11-dev
          python3-matplotlib python3-h5py python3-numpy  # the report's figures (/usr/bin/python3)
          openmpi-bin libopenmpi-dev)                     # mpirun sweeps (segflow calibrate)

# The test suite's browser check of the report (tests/browser/check_report.py) needs headless
# Chromium (about 350 MB; measured 29 s to install here), its LAMMPS checks Debian's lammps (the
# 2022 package, lmp; 13.6 MB to fetch, 70 MB installed, 15 s here): installed for `test` only.
[ "$mode" = "test" ] && packages+=(chromium lammps)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "segflow setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

jobs=$(nproc 2>/dev/null || echo 2)
build() {  # build DIR [cmake options...]
  local dir=$1; shift
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  fi
  cmake --build "$dir" -j "$jobs"
}

case "$mode" in
  build)
    build build ;;
  main)
    build build
    ./build/bin/segflow pipeline "${@:2}" ;;
  test)
    build build
    ctest --test-dir build --output-on-failure -j "$jobs" ;;
  sanitize)
    # Every test but the long DEM shear-cell integration test (label "physics"), which runs in the
    # Release suite above: under the sanitizers it would take most of an hour.
    # The fuzzer runs 1 000 mutants (seed 1) in the Release suite; here 300 others (seed 2), for
    # the memory errors only the sanitizers see (1 000 under ASan took 6 of CI's 24 minutes).
    build build-sanitize -DSEGFLOW_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEGFLOW_FUZZ_SEED=2 \
      -DSEGFLOW_FUZZ_MUTANTS=300
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir build-sanitize --output-on-failure -j "$jobs" -LE physics ;;
  *)
    echo "usage: scripts/setup.sh [build|main|test|sanitize]" >&2
    exit 2 ;;
esac
