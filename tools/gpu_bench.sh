#!/usr/bin/env bash
# GPU benchmark: scenes/cd.toml at 1920 × 1080, one sample per pixel per frame, on the first
# discrete GPU that `glint info --devices` lists (else the default device). Prints the median
# frame time of FRAMES frames after WARMUP warm-up frames, the fastest and slowest, and the
# stage shares of GPU time from the same run (`glint profile`, timestamp queries around every
# dispatch). The paper's PLTFalcor renders its CD scene at 1080p in 42 ms on an RTX 3090.
# Usage: tools/gpu_bench.sh   (GPU_BENCH_RES=WxH, GPU_BENCH_FRAMES, GPU_BENCH_WARMUP, GLINT=path
# to a built glint to skip the build, GPU_BENCH_SCENE for another scene). Last, the denoiser's
# time for one frame at the same resolution.
set -euo pipefail
cd "$(dirname "$0")/.."
res=${GPU_BENCH_RES:-1920x1080}
frames=${GPU_BENCH_FRAMES:-30}
warmup=${GPU_BENCH_WARMUP:-3}
scene=${GPU_BENCH_SCENE:-scenes/cd.toml}
if [ -z "${GLINT:-}" ]; then
    cargo build --release -q
    GLINT=target/release/glint
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$GLINT" info --devices | tee "$out/devices.txt"
device=$(awk -F: '/discrete GPU/ { print $1; exit }' "$out/devices.txt")
args=()
[ -n "$device" ] && args=(--device "$device")
"$GLINT" profile "$scene" --resolution "$res" --spp $((frames + warmup)) --json "$out/profile.json" \
    "${args[@]}" > "$out/profile.txt"
python3 - "$out/profile.json" "$warmup" <<'PY'
import json, statistics, sys
p = json.load(open(sys.argv[1]))
warm = int(sys.argv[2])
frames = p["pass_ms"][warm:]
if not frames:
    sys.exit("no frames after the warm-up")
print(f"{p['scene']} at {p['width']}x{p['height']}, 1 spp per frame, on {p['device']}")
print(f"frame time: median {statistics.median(frames):.2f} ms over {len(frames)} frames "
      f"(fastest {min(frames):.2f}, slowest {max(frames):.2f}; {warm} warm-up frames left out)")
stages = {}
for b in p["bounces"]:
    for k, v in b.items():
        if k.endswith("_ms"):
            stages[k[:-3]] = stages.get(k[:-3], 0.0) + v
total = sum(stages.values())
print("GPU time by stage: " + ", ".join(f"{k} {100 * v / total:.1f} %" for k, v in
                                        sorted(stages.items(), key=lambda kv: -kv[1]) if v > 0))
PY
# The denoiser's cost per frame at the same resolution (docs/denoising.md): glint's own timing of
# the filter (AOV reduction, transfers, five dispatches, readback) after a 1-spp render.
"$GLINT" "${args[@]}" render "$scene" --resolution "$res" --spp 1 --denoise --checkpoint-every 0 \
    -o "$out/denoised.exr" 2>&1 | grep -E "denoised \(|^rendered" || true
