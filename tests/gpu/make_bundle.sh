#!/usr/bin/env bash
# Builds the CUDA backend here (build-cuda/, -DSEGFLOW_CUDA=ON: nvcc, no GPU needed) and packs
# segflow and segflow_dem_tests with the shared libraries they load (not glibc's, not the GPU
# driver's) into tests/gpu/bundle/, for a GPU machine that has a driver but not the project's
# libraries: carry tests/gpu/bundle to it and run tests/gpu/run_device_checks.sh, which uses the
# bundle when it cannot build there. The bundle is ignored by git (.git/info/exclude).
set -eu -o pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
B=$ROOT/build-cuda
D=$ROOT/tests/gpu/bundle
NVCC=${NVCC:-$(command -v nvcc || echo /usr/local/cuda/bin/nvcc)}
cmake -S "$ROOT" -B "$B" -DCMAKE_BUILD_TYPE=Release -DSEGFLOW_CUDA=ON -DCMAKE_CUDA_COMPILER="$NVCC" > /dev/null
cmake --build "$B" -j "${JOBS:-1}" --target segflow segflow_dem_tests
rm -rf "$D"
mkdir -p "$D/bin" "$D/lib"
cp "$B/bin/segflow" "$B/bin/segflow_dem_tests" "$D/bin/"
# Every library the two load, except the C library's own and the driver's, which the GPU
# machine provides in versions that match its kernel and GPU.
skip='^(linux-vdso|ld-linux|libc\.so|libm\.so|libdl\.so|libpthread\.so|librt\.so|libresolv\.so|libcuda\.so|libnvidia)'
for exe in "$D"/bin/*; do
  ldd "$exe" | awk '$3 ~ /^\// {print $1, $3}' | while read -r name path; do
    if ! [[ $name =~ $skip ]]; then cp -L -n "$path" "$D/lib/"; fi
  done
done
grep -qx '/tests/gpu/bundle/' "$ROOT/.git/info/exclude" 2>/dev/null || echo '/tests/gpu/bundle/' >> "$ROOT/.git/info/exclude"
echo "built $(date -u +%FT%TZ) on $(hostname) from $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet || echo ' + local changes') with $("$NVCC" --version | tail -1)" > "$D/SOURCE"
du -sh "$D"
cat "$D/SOURCE"
