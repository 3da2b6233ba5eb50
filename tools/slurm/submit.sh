#!/usr/bin/env bash
# Renders a glint scene on a Slurm cluster: a job array whose N tasks each render a share of the
# sample range (render-task.sh), then a merge job that runs when all of them have succeeded
# (merge-task.sh). See docs/distributed.md.
#
#   tools/slurm/submit.sh SCENE -o OUT.exr --tasks N (--spp S | --samples A..B)
#       [--gpus-per-task G] [--cpus-per-task C] [--partition P] [--time T]
#       [--sbatch "EXTRA SBATCH ARGS"] [-- GLINT RENDER ARGS...]
#
# A --denoise [svgf|eaw] among the render arguments denoises the merged image (the tasks render
# with --aov instead).
# The parts go to OUT.parts/ (part-A-B.exr and task-I.log, one per task; merge.log). Running the
# same command again after a failure resubmits: finished parts are rendered again (identically),
# interrupted ones are continued. More samples later: submit another range (--samples 64..128)
# to another OUT and `glint merge OUT.exr OUT2.exr -o ALL.exr`.
#
# GLINT is the glint binary the tasks run (default: `glint` on PATH, else this checkout's
# target/release/glint); it must be reachable from the compute nodes under the same path.
# Prints the array job id and the merge job id.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
usage() {
  sed -n '5,8p' "$0" | sed 's/^# \{0,3\}//' >&2
  exit 2
}
scene="" out="" tasks="" spp="" range="" gpus="" cpus="" partition="" time="" extra=""
render_args=()
while [ $# -gt 0 ]; do
  case $1 in
    -o | --output) out=$2; shift 2 ;;
    --tasks) tasks=$2; shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    --samples) range=$2; shift 2 ;;
    --gpus-per-task) gpus=$2; shift 2 ;;
    --cpus-per-task) cpus=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    --time) time=$2; shift 2 ;;
    --sbatch) extra=$2; shift 2 ;;
    --) shift; render_args=("$@"); break ;;
    -h | --help) usage ;;
    -*) echo "submit.sh: unknown option $1" >&2; usage ;;
    *) [ -z "$scene" ] || { echo "submit.sh: one scene only ($scene, $1)" >&2; exit 2; }; scene=$1; shift ;;
  esac
done
[ -n "$scene" ] && [ -n "$out" ] && [ -n "$tasks" ] || usage
[ -f "$scene" ] || { echo "submit.sh: $scene: no such scene file" >&2; exit 2; }
case $tasks in '' | *[!0-9]* | 0) echo "submit.sh: --tasks $tasks: give a positive whole number" >&2; exit 2 ;; esac
if [ -n "$spp" ] && [ -n "$range" ]; then
  echo "submit.sh: give --spp or --samples, not both" >&2; exit 2
elif [ -n "$spp" ]; then
  first=0 end=$spp
elif [ -n "$range" ]; then
  first=${range%%..*} end=${range##*..}
else
  echo "submit.sh: give --spp S or --samples A..B" >&2; exit 2
fi
for v in "$first" "$end"; do
  case $v in '' | *[!0-9]*) echo "submit.sh: sample range $first..$end: give whole numbers" >&2; exit 2 ;; esac
done
if [ "$end" -le "$first" ]; then
  echo "submit.sh: sample range $first..$end is empty" >&2; exit 2
fi
if [ "$tasks" -gt $((end - first)) ]; then
  echo "submit.sh: --tasks $tasks is more than the $((end - first)) samples to share out" >&2; exit 2
fi
glint=${GLINT:-$(command -v glint || echo "$here/../../target/release/glint")}
[ -x "$glint" ] || { echo "submit.sh: no glint binary at $glint (build with cargo build --release, or set GLINT)" >&2; exit 2; }
glint=$(cd "$(dirname "$glint")" && pwd)/$(basename "$glint")
scene=$(cd "$(dirname "$scene")" && pwd)/$(basename "$scene")
mkdir -p "$(dirname "$out")"
out=$(cd "$(dirname "$out")" && pwd)/$(basename "$out")
parts=${out%.exr}.parts
mkdir -p "$parts"
# Parts of another split in the folder would overlap this one's: refuse them by name.
declare -A planned=()
for ((i = 0; i < tasks; i++)); do
  planned["part-$((first + i * (end - first) / tasks))-$((first + (i + 1) * (end - first) / tasks)).exr"]=1
done
for f in "$parts"/part-*.exr; do
  [ -e "$f" ] || continue
  if [ -z "${planned[$(basename "$f")]:-}" ]; then
    echo "submit.sh: $f is not a part of this split ($tasks tasks over $first..$end); remove it or choose another -o" >&2
    exit 2
  fi
done
# --denoise among the render arguments denoises the merged image, not each part: the tasks
# render the AOVs it needs (--aov), and the merge job runs `glint merge --denoise`.
task_args=() merge_args=()
for ((i = 0; i < ${#render_args[@]}; i++)); do
  a=${render_args[$i]}
  case $a in
    --denoise=*) task_args+=(--aov); merge_args=(--denoise "${a#--denoise=}") ;;
    --denoise)
      task_args+=(--aov); merge_args=(--denoise svgf)
      next=${render_args[$((i + 1))]:-}
      if [ "$next" = svgf ] || [ "$next" = eaw ]; then merge_args=(--denoise "$next"); i=$((i + 1)); fi ;;
    *) task_args+=("$a") ;;
  esac
done
common=(--parsable)
[ -z "$partition" ] || common+=(--partition "$partition")
[ -z "$time" ] || common+=(--time "$time")
read -r -a extra_args <<<"$extra"
array=("${common[@]}" "${extra_args[@]}" --job-name glint-render --array "0-$((tasks - 1))" --output "$parts/task-%a.log")
[ -z "$gpus" ] || array+=(--gres "gpu:$gpus")
[ -z "$cpus" ] || array+=(--cpus-per-task "$cpus")
array_id=$(sbatch "${array[@]}" "$here/render-task.sh" "$glint" "$scene" "$parts" "$first" "$end" "$tasks" "${task_args[@]}")
array_id=${array_id%%;*}
merge_id=$(sbatch "${common[@]}" "${extra_args[@]}" --job-name glint-merge --dependency "afterok:$array_id" \
  --kill-on-invalid-dep=yes --output "$parts/merge.log" "$here/merge-task.sh" "$glint" "$parts" "$out" "${merge_args[@]}")
merge_id=${merge_id%%;*}
echo "$array_id $merge_id"
echo "submit.sh: array job $array_id ($tasks tasks, samples $first..$end) and merge job $merge_id -> $out" >&2
