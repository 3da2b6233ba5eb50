#!/usr/bin/env bash
# Per-BSDF cost in the sample and solve stages relative to a Lambertian:
# one sphere that fills the view, made of each material in turn, under a 1° sun and a
# constant sky, profiled with `glint profile` (timestamp queries around every dispatch) in one
# run. Prints, per material: sample-BSDF µs per hit, solve µs per connection, both also as a
# ratio to the Lambertian sphere, and the whole frame's Msamples/s.
# Each sphere runs the kernels specialized to its material kind (the Lambertian one the
# Lambertian-only build-time variant): that is what glint picks for it.
# Usage: tools/bench_materials.sh [MODE]   (default sample-solve). Needs python3 for the table.
# BENCH_ONLY (space-separated names) restricts the run; GLINT_BENCH_EXTRA adds materials.
set -euo pipefail
cd "$(dirname "$0")/.."
export LP_NUM_THREADS=${LP_NUM_THREADS:-2}
mode=${1:-sample-solve}
# GLINT=path/to/glint profiles another build (e.g. one of an earlier commit) for a before/after.
if [ -n "${GLINT:-}" ]; then
  G=$GLINT
else
  cargo build --release -q
  G=target/release/glint
fi
out=${BENCH_OUT:-/tmp/glint-bench-materials}
mkdir -p "$out"
declare -A M
M[lambertian]='type = "lambertian"
albedo = 0.7'
M[dielectric]='type = "dielectric"
ior = "bk7"'
M[conductor]='type = "conductor"
ior = "au"'
M[rough_conductor]='type = "rough_conductor"
ior = "au"
sigma_h = 0.05
psd = { type = "gaussian", correlation_length = 2.0 }'
M[rough_dielectric]='type = "rough_dielectric"
ior = "bk7"
sigma_h = 0.05
psd = { type = "abc", b = 4.0, c = 3.0 }'
M[thin_film]='type = "thin_film"
layers = [{ thickness = 350.0, ior = 1.33 }]'
M[multilayer]='type = "thin_film"
layers = [{ thickness = 90.0, ior = "tio2" }, { thickness = 95.0, ior = "sio2" }, { thickness = 90.0, ior = "tio2" }, { thickness = 95.0, ior = "sio2" }]
substrate = "bk7"'
M[grating]='type = "grating"
ior = "al"
profile = "sinusoidal"
period = 1.6
height = 0.1
direction = [1, 0, 0]'
M[coated_grating]='type = "grating"
ior = "al"
coating_ior = 1.58
profile = "sinusoidal"
period = 1.6
height = 0.07
direction = [1, 0, 0]'
M[transmission_grating]='type = "grating"
ior = 1.5
transmissive = true
profile = "sinusoidal"
period = 1.6
height = 0.25
direction = [1, 0, 0]'
# The transmission grating under a coat (the grooves between n_c = 1.6 and the glass).
M[coated_transmission_grating]="${M[transmission_grating]}"'
coating_ior = 1.6'
# The bare grating with a second axis.
M[crossed_grating]="${M[grating]}"'
crossed = { period = 1.2, height = 0.1, profile = "sinusoidal" }'
M[coated_rough]='type = "coated_rough"
ior = "cu"
layers = [{ thickness = 110.0, ior = "cu2o" }]
sigma_h = 0.03
psd = { type = "abc", b = 4.0, c = 3.0 }'
M[birefringent]='type = "birefringent"
ior = "polycarbonate"
thickness = 2000.0
delta_n = 5e-4'
extra=${GLINT_BENCH_EXTRA:-}   # more "name|toml" entries, ';;'-separated
rest="$extra"
while [ -n "$rest" ]; do
  p="${rest%%;;*}"
  if [[ "$rest" == *";;"* ]]; then rest="${rest#*;;}"; else rest=""; fi
  [ -n "$p" ] && M[${p%%|*}]="${p#*|}"
done
names=(lambertian dielectric conductor rough_conductor rough_dielectric thin_film multilayer coated_rough birefringent
       grating coated_grating transmission_grating coated_transmission_grating crossed_grating)
for k in "${!M[@]}"; do [[ " ${names[*]} " == *" $k "* ]] || names+=("$k"); done
# BENCH_ONLY="lambertian grating ..." profiles only those (the Lambertian is the baseline).
if [ -n "${BENCH_ONLY:-}" ]; then read -r -a names <<< "$BENCH_ONLY"; fi
for name in "${names[@]}"; do
  cat > "$out/$name.toml" <<TOML
[camera]
position = [0.0, 0.0, 2.2]
look_at = [0.0, 0.0, 0.0]
fov = 30.0
resolution = [96, 96]
[render]
max_depth = 4
[[material]]
name = "m"
${M[$name]}
[[shape]]
type = "sphere"
radius = 0.6
subdivisions = 5
material = "m"
[[light]]
type = "distant"
direction = [0.4, -1.0, -0.6]
angular_diameter = 1.0
irradiance = 2.0
[[light]]
type = "environment"
radiance = 0.3
TOML
  $G profile "$out/$name.toml" --mode "$mode" --spp 8 --json "$out/$name.json" > "$out/$name.log" 2>&1 \
    || { echo "$name: profile failed, see $out/$name.log"; continue; }
done
python3 - "$out" "${names[@]}" <<'PY'
import json, sys, os
out, names = sys.argv[1], sys.argv[2:]
rows = {}
for n in names:
    p = os.path.join(out, n + ".json")
    if not os.path.exists(p):
        continue
    d = json.load(open(p))
    b = d["bounces"]
    hits = sum(x["hits"] for x in b)
    conns = sum(x["solve_connections"] for x in b)
    rows[n] = (1e3 * sum(x["sample_bsdf_ms"] for x in b) / max(hits, 1),
               1e3 * sum(x["solve_ms"] for x in b) / max(conns, 1),
               d["samples_per_s"] / 1e6)
if "lambertian" not in rows:
    sys.exit("no Lambertian baseline")
ls, lv, _ = rows["lambertian"]
print("| material | sample µs/hit | × Lambertian | solve µs/conn | × Lambertian | Msamples/s |")
print("|---|---|---|---|---|---|")
for n, (s, v, m) in rows.items():
    print(f"| {n} | {s:.3f} | {s/ls:.2f} | {v:.3f} | {v/lv:.2f} | {m:.3f} |")
PY
