#!/usr/bin/env bash
# Main job on the embedded default: sets up, builds the `objslam` program,
# generates the default synthetic office sequence, replays it through the full
# pipeline (tracker + LSAP association, LLM priors, online solver), evaluates
# it against its ground truth and writes map, trajectory, report and plots.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/demo}
JOBS=${JOBS:-$(nproc)}
BUILD=${OBJSLAM_BUILD_ROOT:-$PWD/build}
export CCACHE_DIR=${CCACHE_DIR:-$BUILD/.ccache}
mkdir -p "$BUILD"
bash tools/setup.sh
cmake -S . -B "$BUILD/native" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$BUILD/native" -j "$JOBS" --target objslam
"$BUILD/native/apps/objslam" demo --out "$OUT"
