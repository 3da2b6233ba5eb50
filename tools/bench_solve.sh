#!/usr/bin/env bash
# The solve-stage figures, measured in one run (lavapipe): per-stage GPU time shares
# and the solve's cost per connection at each bounce (its cost against path depth) in each
# render mode on scenes/rough_metals.toml, the Lambertian Cornell box for comparison, and the
# variance ratio coherent / sample-solve of tests/it/modes.rs.
# Usage: tools/bench_solve.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export LP_NUM_THREADS=${LP_NUM_THREADS:-4}
cargo build --release -q
G=target/release/glint
out=${BENCH_OUT:-/tmp/glint-bench}
mkdir -p "$out"
for mode in sample-solve coherent pc-sampling ray-optics; do
  echo "== rough_metals.toml, $mode, 128x128, 8 spp"
  $G profile scenes/rough_metals.toml --mode "$mode" --spp 8 --resolution 128x128 \
    --json "$out/rough_metals_$mode.json" | sed -n '/^bounce/,/^throughput/p'
done
echo "== cornell.toml (Lambertian-only kernels), 128x128, 8 spp"
$G profile scenes/cornell.toml --spp 8 --resolution 128x128 | sed -n '/^bounce/,/^throughput/p'
echo "== variance ratio coherent / sample-solve (tests/it/modes.rs highlight scene)"
cargo test --release -q --test it modes::sample_solve -- --nocapture 2>&1 | grep "variance ratio"
