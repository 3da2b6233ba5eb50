#!/usr/bin/env bash
# Cold kernel compile per shipped scene: renders each scene at 8 × 8, 1 spp, twice, with an
# empty Mesa shader cache of its own and then with that cache filled. Prints per scene the
# cold and the warm wall time, their difference (the kernels' compile time: lavapipe compiles
# a pipeline's machine code at its first dispatch, so pipeline creation alone does not show
# it) and the sample and solve kernels the scene runs.
# Usage: tools/bench_compile.sh [SCENE...]   (default scenes/*.toml)
# GLINT=path/to/glint compares another build (e.g. one of an earlier commit).
set -euo pipefail
cd "$(dirname "$0")/.."
export LP_NUM_THREADS=${LP_NUM_THREADS:-2}
if [ -z "${GLINT:-}" ]; then
    cargo build --release -q
    GLINT=target/release/glint
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
[ $# -gt 0 ] || set -- scenes/*.toml
printf '%-20s %8s %8s %8s  %s\n' scene "cold s" "warm s" "compile" "sample and solve pipelines"
for scene in "$@"; do
    name=$(basename "$scene" .toml)
    cache="$out/cache-$name"
    run() {
        local t0 t1
        t0=$(date +%s.%N)
        MESA_SHADER_CACHE_DIR="$cache" GLINT_KERNEL_TIMES=1 "$GLINT" render "$scene" --spp 1 \
            --resolution 8x8 --checkpoint-every 0 -o "$out/$name.exr" 2>"$out/$name.$1.log" >/dev/null
        t1=$(date +%s.%N)
        echo "$t0 $t1"
    }
    cold=$(run cold)
    warm=$(run warm)
    python3 - "$out/$name.cold.log" "$name" $cold $warm <<'PY'
import re, sys
log, name = sys.argv[1], sys.argv[2]
c0, c1, w0, w1 = map(float, sys.argv[3:7])
names = [m.group(1) for m in (re.match(r"glint: pipeline (\S+): ", l) for l in open(log)) if m]
big = [n for n in names if "sample_bsdf" in n or "solve" in n]
print(f"{name:20s} {c1 - c0:8.2f} {w1 - w0:8.2f} {c1 - c0 - (w1 - w0):8.2f}  " + ", ".join(big))
PY
done
