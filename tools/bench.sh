#!/usr/bin/env bash
# Benchmarks reported in the issue notes, measured in one run on this machine (lavapipe):
# glint on the default scene and on the 1.39 M-triangle scene (both BVH layouts), the
# per-stage profile, and glint vs Mitsuba 3 on the Mitsuba comparison scene.
# Usage: tools/bench.sh [MITSUBA_PYTHON]   (Mitsuba part skipped without a Python that has it)
set -euo pipefail
cd "$(dirname "$0")/.."
export LP_NUM_THREADS=${LP_NUM_THREADS:-4}
cargo build --release -q
G=target/release/glint
out=${BENCH_OUT:-/tmp/glint-bench}
mkdir -p "$out"
echo "== default scene (cornell.toml), 64 spp"
$G render scenes/cornell.toml -o "$out/cornell.exr" --spp 64 | head -1
echo "== dense scene (1.39 M triangles), 8 spp, CWBVH then BVH2"
$G render scenes/dense.toml -o "$out/dense.exr" --spp 8 --bvh cwbvh | head -1
$G render scenes/dense.toml -o "$out/dense2.exr" --spp 8 --bvh bvh2 | head -1
echo "== profiles"
$G profile scenes/cornell.toml --spp 16 --json "$out/cornell_profile.json" | sed -n '/^ total/,/^BVH/p'
$G profile scenes/dense.toml --spp 4 --json "$out/dense_profile.json" | sed -n '/^ total/,/^BVH/p'
echo "== Mitsuba comparison scene: glint, 256 spp"
$G render tests/data/mitsuba_cornell/scene.toml -o "$out/mitsuba_scene_glint.exr" --spp 256 | head -1
PY=${1:-}
if [ -n "$PY" ] && "$PY" -c "import mitsuba" 2>/dev/null; then
  echo "== Mitsuba 3 on the same scene, 256 spp"
  DRJIT_LIBLLVM_PATH=${DRJIT_LIBLLVM_PATH:-/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1} \
    "$PY" tools/mitsuba_reference.py tests/data/mitsuba_cornell/scene.toml /dev/null --spp 256 --bench --variant llvm_ad_spectral_polarized
  "$PY" tools/mitsuba_reference.py tests/data/mitsuba_cornell/scene.toml /dev/null --spp 64 --bench --variant scalar_spectral_polarized
fi
