#!/usr/bin/env bash
# Installs the Debian packages glint needs when any is missing (Vulkan loader, Mesa lavapipe,
# the Khronos validation layer, Debian's shaderc/glslang/SPIRV-Tools static libraries, g++
# for libstdc++, DejaVu fonts for the charts, Slurm and munge for the cluster test). Used by the README's two commands and by .ci/run. Idempotent and quiet
# when everything is present.
set -euo pipefail
packages=(libvulkan1 mesa-vulkan-drivers vulkan-validationlayers libshaderc-dev glslang-dev spirv-tools g++ fonts-dejavu-core slurm-wlm munge)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "glint: installing missing Debian packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
