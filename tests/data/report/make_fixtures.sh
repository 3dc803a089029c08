#!/bin/bash
# Regenerates the report test fixtures (small, committed; architecture.md rule 10) from a build:
#   bash tests/data/report/make_fixtures.sh build/bin/segflow [CALIBRATION_DIR]
# calibration.h5 is the quick R = 2 sweep (`segflow calibrate cases/calibrate_R2_quick.toml`,
# about 14 min of DEM), copied as written; the continuum fields are the 1D chute on a coarse
# 40-cell grid with every closure; the benchmark is `bench continuum --quick` on the shear layer.
set -euo pipefail
segflow=${1:?path to the segflow executable}
cal=${2:-results/calibrate_R2_quick}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
rm -rf "$here/chute_1d" "$here/bench_continuum" "$here/tumbler_2d"
cp "$cal/calibration.h5" "$here/calibration.h5"
"$segflow" solve "$root/cases/chute_1d.toml" --models tanh linear quadratic size volume monodisperse \
  --set continuum.solver.cells_z=40 --set continuum.solver.outputs=8 -o "$here/chute_1d"
rm -f "$here"/chute_1d/*.xdmf "$here"/chute_1d/*.csv
# a 2D field with a colour bar beside a profile panel (the layout whose labels once collided)
"$segflow" solve "$root/cases/tumbler_2d.toml" --models tanh linear --set continuum.solver.cells_x=40 \
  --set continuum.solver.cells_z=20 -o "$here/tumbler_2d"
rm -f "$here"/tumbler_2d/*.xdmf "$here"/tumbler_2d/*.csv
"$segflow" bench continuum --quick --scenes shear_layer_h20 -o "$here/bench_continuum"
rm -f "$here"/bench_continuum/*.csv
# a DEM cost study on the tiny test scene (seconds): two of its rows fail (a box too narrow for
# the DEM, a window too short to estimate), which the report must show as failed rows
"$segflow" calibrate "$root/tests/data/calibrate_tiny.toml" --study cost --jobs 2 -o "$here/.study_tmp" || true
mkdir -p "$here/study_cost"
cp "$here/.study_tmp/study_cost/study_cost.h5" "$here/study_cost/study_cost.h5"
rm -rf "$here/.study_tmp"
