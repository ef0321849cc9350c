#!/usr/bin/env bash
# Regenerates the golden regression fixtures (fixtures/golden/<case>/):
# the dataset from the synthetic generator (PGM depth, readable without
# OpenCV) and expected/{map.csv,trajectory.txt} from `objslam run`.
# Review the diff (git diff fixtures/golden) and explain it in the commit.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${OBJSLAM_BUILD_ROOT:-$PWD/build}
cmake -S . -B "$BUILD/native" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$BUILD/native" -j "$(nproc)" --target objslam
BIN="$BUILD/native/apps/objslam"
gen() {  # case scene seed frames run-options...
  # DROP_DEPTH=1: also drop depth/ and depth.txt (a monocular fixture with
  # no images at all; run it with --depth off).
  local name=$1 scene=$2 seed=$3 frames=$4; shift 4
  local dir=fixtures/golden/$name
  rm -rf "$dir"
  mkdir -p "$dir"
  "$BIN" synth --scene "$scene" --seed "$seed" --frames "$frames" --depth-format pgm --quiet --out "$dir/dataset"
  # The pipeline reads no colour unless --odometry vo: keep rgb.txt (it
  # defines the frames) but not the PNGs, so the fixture stays small and
  # readable without OpenCV (depth is 16-bit PGM).
  rm -rf "$dir/dataset/rgb"
  if [[ ${DROP_DEPTH:-0} == 1 ]]; then rm -rf "$dir/dataset/depth" "$dir/dataset/depth.txt"; fi
  printf '%s\n' "$@" > "$dir/options.txt"
  "$BIN" run --dataset "$dir/dataset" --out "$dir/expected.tmp" --quiet "$@"
  mkdir -p "$dir/expected"
  cp "$dir/expected.tmp/map.csv" "$dir/expected.tmp/trajectory.txt" "$dir/expected/"
  rm -rf "$dir/expected.tmp"
}
gen tiny-rgbd tiny 7 30 --odometry file
gen tiny-mono tiny 11 30 --odometry gt --depth off --gravity 0,0,1
# One batch-mode run (all keyframes in one problem, no marginalisation).
gen tiny-batch tiny 7 30 --odometry file --solver batch
# A longer online run: 300 frames of the office scene (>= 10 landmarks),
# noisy odometry, monocular; no images kept, so the fixture stays small.
DROP_DEPTH=1 gen office-long office 3 300 --odometry file --depth off
echo "golden fixtures regenerated: review with git diff --stat fixtures/golden"
