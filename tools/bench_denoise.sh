#!/usr/bin/env bash
# The denoiser's measurements in docs/denoising.md, in one run on this machine (lavapipe):
# per scene (cd, cornell, ore), relMSE of the raw and the denoised (svgf, eaw) images against a
# long reference at 1..64 spp (`glint converge --denoise`), crops side by side, and the
# denoiser's cost at 320x240 and 1920x1080 against one 1-spp frame of cd.toml.
# Usage: tools/bench_denoise.sh [OUT]  (references are made in OUT/ref unless present:
# cornell 1024 spp, ore and cd 256 spp, seed 1000, with --aov for their noise floors)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${GLINT:-}" ]; then cargo build --release -q; fi
G=${GLINT:-target/release/glint}   # GLINT=path: a prebuilt binary
out=${1:-/tmp/glint-denoise}
mkdir -p "$out/ref"
declare -A REF_SPP=([cornell]=1024 [ore]=256 [cd]=256)
# The crops of docs/denoising.md (fractions of the image): the box's edges and shadows, the rough
# ore and the iridescent bubble, the disc's diffraction arcs and the jewel cases.
declare -A CROP=([cornell]=0.25,0.45,0.95,1.0 [ore]=0.15,0.3,0.85,0.8 [cd]=0.05,0.15,0.95,0.8)
for s in cornell ore cd; do
  ref="$out/ref/$s.exr"
  [ -f "$ref" ] || $G render scenes/$s.toml --spp ${REF_SPP[$s]} --seed 1000 --aov --checkpoint-every 0 -o "$ref" | tail -1
  echo "== $s: relMSE against the reference, raw and denoised, 1..64 spp"
  $G converge scenes/$s.toml --reference "$ref" --modes sample-solve --budget 100000 --max-spp 64 \
    --seed 7 --denoise svgf,eaw --out "$out/$s" | grep -v "reaches\|does not reach"
  for spp in 4 64; do
    $G render scenes/$s.toml --spp $spp --seed 7 --denoise --checkpoint-every 0 -o "$out/$s-$spp.exr" | grep -i "denoised\|rendered"
  done
  if python3 -c "import OpenEXR, numpy" 2>/dev/null; then
    python3 tools/denoise_crops.py "$out/$s-4.exr" "$out/$s-64.exr" "$ref" "$out/$s-crops.png" ${CROP[$s]}
  fi
done
echo "== the denoiser's cost per frame (cd.toml, 1 spp)"
for res in 320x240 1920x1080; do
  $G render scenes/cd.toml --spp 1 --seed 7 --resolution $res --denoise --checkpoint-every 0 -o "$out/cd-1spp-$res.exr" | grep -i "denoised\|rendered"
done
