#!/usr/bin/env bash
# The merge job after a glint job array: combines PARTS/part-*.exr into OUT (glint merge checks
# the scene hash, the settings and that the sample ranges neither overlap nor leave gaps).
# Submitted by submit.sh as
#   sbatch --dependency=afterok:ARRAY_JOB merge-task.sh GLINT PARTS OUT [--denoise METHOD]
#SBATCH --open-mode=append
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: merge-task.sh GLINT PARTS OUT [MERGE ARGS...]" >&2
  exit 2
fi
glint=$1 parts=$2 out=$3
shift 3
shopt -s nullglob
files=("$parts"/part-*.exr)
if [ ${#files[@]} -eq 0 ]; then
  echo "merge-task.sh: no parts in $parts" >&2
  exit 1
fi
exec "$glint" merge "${files[@]}" -o "$out" "$@"
