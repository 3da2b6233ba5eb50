#!/usr/bin/env bash
# Fuzzes every loader (src/scene/fuzz.rs) for MINUTES minutes (default 10) from FUZZ_SEED
# (default 1); prints the executions per input and every crashing input it kept.
#   tools/fuzz.sh 30
set -euo pipefail
cd "$(dirname "$0")/.."
minutes=${1:-10}
FUZZ_SECONDS=$((minutes * 60)) FUZZ_SEED=${FUZZ_SEED:-1} \
    cargo test --release --lib scene::fuzz::fuzz_loaders_long -- --ignored --nocapture
