#!/usr/bin/env bash
# One task of a glint job array: renders its share of the sample range to PARTS/part-A-B.exr.
# Submitted by submit.sh as
#   sbatch --array=0-(N-1) render-task.sh GLINT SCENE PARTS FIRST END N [RENDER ARGS...]
# Task i of N renders samples FIRST+⌊i·S/N⌋ .. FIRST+⌊(i+1)·S/N⌋ (S = END-FIRST), so the tasks
# cover FIRST..END exactly once whatever N is. A requeued or preempted task runs this script
# again: glint continues the interrupted render it finds at its -o (a checkpoint, or the
# partial image written on SIGTERM) instead of starting over.
#
# Device: GLINT_DEVICE when set (anything `glint --device` takes); else the GPU Slurm gave the
# task (SLURM_STEP_GPUS / SLURM_JOB_GPUS, or CUDA_VISIBLE_DEVICES), named by its UUID so the
# Vulkan device is the same physical GPU; else Mesa's lavapipe (llvmpipe) on the task's CPUs.
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
if [ $# -lt 6 ]; then
  echo "usage: render-task.sh GLINT SCENE PARTS FIRST END TASKS [RENDER ARGS...]" >&2
  exit 2
fi
glint=$1 scene=$2 parts=$3 first=$4 end=$5 tasks=$6
shift 6
task=${SLURM_ARRAY_TASK_ID:?render-task.sh runs as a Slurm array task (sbatch --array)}
span=$((end - first))
a=$((first + task * span / tasks))
b=$((first + (task + 1) * span / tasks))

gpu_uuid() { # physical GPU index or UUID → UUID (nvidia-smi), else empty
  case $1 in
    GPU-*) echo "$1" ;;
    *) command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=uuid --format=csv,noheader -i "$1" 2>/dev/null | head -1 ;;
  esac
}
device=${GLINT_DEVICE:-}
if [ -z "$device" ]; then
  # Slurm's SLURM_*_GPUS hold physical indices (nvidia-smi's); CUDA_VISIBLE_DEVICES may be
  # renumbered inside the job's cgroup, so it is used only as a UUID or as the last resort.
  for g in "${SLURM_STEP_GPUS:-}" "${SLURM_JOB_GPUS:-}" "${CUDA_VISIBLE_DEVICES:-}"; do
    g=${g%%,*}
    if [ -n "$g" ] && [ "$g" != NoDevFiles ]; then
      device=$(gpu_uuid "$g")
      [ -n "$device" ] || device=$g
      break
    fi
  done
fi
device=${device:-llvmpipe}
part="$parts/part-$a-$b.exr"
echo "glint task $task of $tasks (job ${SLURM_ARRAY_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): samples $a..$b on device $device -> $part" >&2
# exec: Slurm's SIGTERM (preemption, time limit, scancel, requeue) reaches glint itself, which
# writes the image so far, marked interrupted, for the next run to continue.
exec "$glint" --device "$device" render "$scene" --samples "$a..$b" -o "$part" "$@"
