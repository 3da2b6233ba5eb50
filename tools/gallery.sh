#!/usr/bin/env bash
# Renders every scene in scenes/ with its own settings (resolution, spp) into docs/gallery/
# (PNG previews, EXRs in $GALLERY_EXR or /tmp) and prints the table of docs/gallery.md: resolution,
# spp, time and samples/s on this machine's device. Usage: tools/gallery.sh [SCENE ...]
# GALLERY_ARGS adds render options to every scene, e.g. GALLERY_ARGS="--spp 16 --resolution 160x120".
set -euo pipefail
cd "$(dirname "$0")/.."
export LP_NUM_THREADS=${LP_NUM_THREADS:-4}
cargo build --release -q
G=target/release/glint
mkdir -p docs/gallery
exr=${GALLERY_EXR:-/tmp/glint-gallery}
mkdir -p "$exr"
scenes=("$@")
[ ${#scenes[@]} -eq 0 ] && scenes=(scenes/*.toml)
echo "| scene | image | resolution | spp | time | Msamples/s |"
echo "|---|---|---|---|---|---|"
for s in "${scenes[@]}"; do
  n=$(basename "$s" .toml)
  [ "$n" = dense ] && continue   # the BVH benchmark scene, not a picture
  line=$($G render "$s" -o "$exr/$n.exr" ${GALLERY_ARGS:-} 2>&1 | grep '^rendered') || { echo "| $n | failed | | | | |"; continue; }
  cp "$exr/$n.png" "docs/gallery/$n.png"
  # "rendered WxH, N spp in T s: M Msamples/s, ..."
  res=$(sed -E 's/^rendered ([0-9]+x[0-9]+).*/\1/' <<< "$line")
  spp=$(sed -E 's/.* ([0-9]+) spp.*/\1/' <<< "$line")
  t=$(sed -E 's/.* in ([0-9.]+) s:.*/\1/' <<< "$line")
  ms=$(sed -E 's/.*: ([0-9.]+) Msamples\/s.*/\1/' <<< "$line")
  echo "| \`$n\` | ![$n](gallery/$n.png) | $res | $spp | ${t} s | $ms |"
done
