#!/usr/bin/env bash
# The transport sweep of cases/drag_R2.toml: the species drive in the main job's bed at five
# concentrations and two shear rates (gammadot = 10/s, I ~ 0.04, and 25/s, I ~ 0.1), three beds
# each, and the linearity checks (a weaker drive beside alpha = 1 at c_l = 0.5, 0.7, 0.9). Resumable: a finished point
# (OUT/<point>/dem_run.h5) is skipped, a killed one continues from its checkpoint. Runs JOBS beds
# at a time, one thread each. Then: segflow transport OUT/*/dem_run.h5 -o OUT/reduced
#
#   bash scripts/run_transport_sweep.sh OUT [SEGFLOW] [JOBS]      (39 beds, about 45 min on 2 cores)
#   bash scripts/run_transport_sweep.sh OUT [SEGFLOW] --list      (print the commands only)
set -euo pipefail
out=${1:?usage: run_transport_sweep.sh OUT [SEGFLOW] [JOBS|--list]}
bin=${2:-build/bin/segflow}
jobs=${3:-2}
root=$(cd "$(dirname "$0")/.." && pwd)
scene=$root/cases/drag_R2.toml
mkdir -p "$out"
commands() {
  local seeds=(101 102 103)
  for c in 0.1 0.3 0.5 0.7 0.9; do
    for s in "${seeds[@]}"; do
      echo "g10_a1_c${c}_s${s} --set dem.c_l=$c --set dem.seed=$s"
      # same strain (40) in the window at 25/s; snapshots often enough for the MSD's lags (3-10 strains)
      echo "g25_a1_c${c}_s${s} --set dem.c_l=$c --set dem.seed=$s --set dem.flow.shear_rate=25 --set dem.run.shear_time=2.0 --set dem.run.average_start=0.4 --set dem.run.snapshot_interval=0.04 --set dem.run.block_time=0.4"
    done
  done
  # the linearity checks: a weaker drive where the small grains carry the most per grain
  # (alpha c_l / c_s of their weight: 9 at c_l = 0.9 with alpha = 1)
  for s in "${seeds[@]}"; do
    echo "g10_a0.5_c0.5_s${s} --set dem.c_l=0.5 --set dem.seed=$s --set dem.species_drive.strength=0.5"
    echo "g10_a0.5_c0.7_s${s} --set dem.c_l=0.7 --set dem.seed=$s --set dem.species_drive.strength=0.5"
    echo "g10_a0.25_c0.9_s${s} --set dem.c_l=0.9 --set dem.seed=$s --set dem.species_drive.strength=0.25"
  done
}
run_point() {  # name, then the overrides
  local name=$1; shift
  local dir=$out/$name
  [ -f "$dir/dem_run.h5" ] && return 0
  local resume=()
  [ -f "$dir/dem_checkpoint.h5" ] && resume=(--resume)
  "$bin" dem "$scene" "$@" --threads 1 -o "$dir" "${resume[@]}" > "$out/$name.log" 2>&1
}
if [ "$jobs" = "--list" ]; then commands; exit 0; fi
export -f run_point; export out bin scene
commands | xargs -P "$jobs" -I{} bash -c 'run_point {}'
