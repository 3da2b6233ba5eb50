#!/usr/bin/env bash
# Runs the release binary on malformed, extreme and hostile inputs (scene fields, OBJ files,
# command-line values, outputs) and sorts each outcome: error (non-zero exit with a message),
# rendered (exit 0), panic (exit 101 or "panicked"), hang (past 120 s). Prints one line per
# input with the first line of its message, then the counts.
#   cargo build --release && tools/hardening_probe.sh
set -uo pipefail
cd "$(dirname "$0")/.."
glint=${GLINT:-$PWD/target/release/glint}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
declare -A count=([error]=0 [rendered]=0 [panic]=0 [hang]=0)

base() {
    cat <<'EOF'
[camera]
position = [0, 1, 3]
look_at = [0, 1, 0]
fov = 40
resolution = [16, 12]
[render]
spp = 1
[[material]]
name = "white"
type = "lambertian"
albedo = 0.5
[[shape]]
type = "sphere"
radius = 0.5
material = "white"
[[light]]
type = "environment"
radiance = 1.0
EOF
}

# probe NAME SCENE-TEXT [glint args...]: SCENE-TEXT goes to $work/NAME/scene.toml.
probe() {
    local name=$1 text=$2
    shift 2
    local d="$work/$(echo "$name" | tr -c 'a-zA-Z0-9\n' _)"
    mkdir -p "$d"
    printf '%s\n' "$text" >"$d/scene.toml"
    local args=("$@")
    [ ${#args[@]} -eq 0 ] && args=(render "$d/scene.toml" -o "$d/out.exr")
    args=("${args[@]//SCENE/$d/scene.toml}")
    args=("${args[@]//DIR/$d}")
    local out rc
    # shellcheck disable=SC2086
    out=$(cd "$d" && timeout 120 env GLINT_VALIDATION=1 ${EXTRA_ENV:-} "$glint" "${args[@]}" 2>&1)
    rc=$?
    local kind
    if [ $rc -eq 124 ]; then kind=hang
    elif [ $rc -eq 101 ] || grep -q panicked <<<"$out"; then kind=panic
    elif [ $rc -eq 0 ]; then kind=rendered
    else kind=error
    fi
    if [ $kind = rendered ] && grep -q "validation error" <<<"$out"; then kind="rendered (validation error)"; fi
    count[${kind%% *}]=$((${count[${kind%% *}]} + 1))
    local msg
    msg=$(grep -m1 -E "error|panicked|dropped" <<<"$out" | cut -c1-200)
    printf '%-10s %-38s %s\n' "$kind" "$name" "${msg:-}"
}

sub() { base | sed "$1"; }

# Command-line values.
for v in "--time-limit 1e30" "--checkpoint-every 1e30" "--checkpoint-every inf" "--checkpoint-every nan" \
    "--checkpoint-every -5" "--spp -1" "--seed -1" "--resolution -5x5" "--resolution 70000x70000" \
    "--max-depth 0" "--watchdog 0" "--watchdog -1"; do
    # shellcheck disable=SC2086
    probe "cli $v" "$(base)" render SCENE -o DIR/out.exr $v
done
probe "converge --budget 1e30" "$(base)" converge SCENE --reference DIR/none.exr --budget 1e30
# Geometry.
for r in 1e17 1e30 1e-15 1e-30 1e11 1e-12; do probe "sphere radius $r" "$(sub "s/radius = 0.5/radius = $r/")"; done
for t in "scale = 1e30" "scale = 1e-30" "translate = [0, 0, 1e38]" "translate = [1e9, 1e9, 1e9]"; do
    probe "transform $t" "$(sub "s/material = \"white\"$/material = \"white\"\ntransform = { $t }/")"
done
probe "cylinder 2^20 segments" "$(sub 's/type = "sphere"/type = "cylinder"\nheight = 1.0\nsegments = 1048576/')"
for n in 65536 131072 262144; do probe "disk $n segments" "$(sub "s/type = \"sphere\"/type = \"disk\"\nsegments = $n/")"; done
obj_scene=$(sub 's/type = "sphere"/type = "obj"\nfile = "m.obj"/; /radius/d')
for o in "v 0 0 0|v 1e18 0 0|v 0 1e18 0|f 1 2 3" "v 0 0 0|v 1 0 0|v 2 0 0|f 1 2 3" "v 0 0 0|v 1 0 0|f 1 2 3" \
    "v nan 0 0|v 1 0 0|v 0 1 0|f 1 2 3" "v 0 0 0|v 1 0 0|v 0 1 0|f 1 2 99"; do
    name="obj ${o//|/; }"
    d="$work/$(echo "$name" | tr -c 'a-zA-Z0-9\n' _)"
    mkdir -p "$d"
    tr '|' '\n' <<<"$o" >"$d/m.obj"
    probe "$name" "$obj_scene"
done
# Lights.
probe "emission scale 1e38" "$(sub 's/albedo = 0.5/albedo = 0.5\nemission = { scale = 1e38 }/')"
probe "environment radiance 1e38" "$(sub 's/radiance = 1.0/radiance = 1e38/')"
probe "distant irradiance 1e38" "$(sub 's/type = "environment"/type = "distant"\ndirection = [0, -1, 0]\nirradiance = 1e38/; /radiance = 1.0/d')"
probe "sky scale 1e38" "$(sub 's/type = "environment"/type = "sky"\ndirection = [0, -1, 0]\nscale = 1e38/; /radiance = 1.0/d')"
probe "unknown light type + field" "$(sub 's/type = "environment"/type = "spot"\ncone = 3/')"
# Arrays and settings.
probe "position with 4 numbers" "$(sub 's/position = \[0, 1, 3\]/position = [0, 1, 3, 4]/')"
probe "resolution with 3 numbers" "$(sub 's/resolution = \[16, 12\]/resolution = [32, 24, 99]/')"
probe "camera at 1e38" "$(sub 's/position = \[0, 1, 3\]/position = [0, 1, 1e38]/')"
probe "render.max_depth = 0" "$(sub 's/spp = 1/spp = 1\nmax_depth = 0/')"
probe "render.max_depth = 4e9" "$(sub 's/spp = 1/spp = 1\nmax_depth = 4000000000/')"
# Outputs.
probe "-o out.png" "$(base)" render SCENE -o DIR/out.png
probe "-o the scene" "$(base)" render SCENE -o SCENE
probe "-o missing folder" "$(base)" render SCENE -o DIR/missing/out.exr
probe "-o unwritable folder" "$(base)" render SCENE -o /proc/out.exr
# Big images.
probe "DCI 4K, 1 spp" "$(base)" render SCENE -o DIR/out.exr --resolution 4096x2160
probe "20000x20000 (device heap)" "$(base)" --device llvmpipe render SCENE -o DIR/out.exr --resolution 20000x20000
# Fault injection: the watchdog.
EXTRA_ENV=GLINT_FAULT=hang@1 probe "GPU hang (GLINT_FAULT)" "$(base)" render SCENE -o DIR/out.exr --spp 4 --watchdog 3
echo
echo "outcomes: ${count[error]} errors, ${count[rendered]} rendered, ${count[panic]} panics, ${count[hang]} hangs"
