#!/usr/bin/env bash
# Builds the libFuzzer targets (sim/fuzz/fuzz_*.cpp) with clang and runs each
# for a bounded time. Exit status is non-zero when any fuzzer finds a crash,
# a sanitizer error, a leak or a broken invariant (it aborts), or fails to build.
#
#   tools/fuzz.sh [SECONDS_PER_TARGET]     (default 20; env FUZZ_BUILD_DIR, JOBS:
#                                           builds with JOBS and runs JOBS fuzzers at a time)
#
# Seeds come from sim/fuzz/corpus/<kind>/; the growing corpora and any crash
# inputs stay in the build folder (crash-* files are printed on failure).
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SECONDS_PER=${1:-20}
BUILD=${FUZZ_BUILD_DIR:-$ROOT/build/fuzz}
JOBS=${JOBS:-1}
export CCACHE_DIR=${CCACHE_DIR:-$ROOT/build/.ccache}

mkdir -p "$BUILD"
gen=()  # a new build folder is configured for Ninja (as in tools/test.sh)
[ -f "$BUILD/CMakeCache.txt" ] || ! command -v ninja > /dev/null || gen=(-GNinja)
if ! cmake -S . -B "$BUILD" "${gen[@]}" -DOBJSLAM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 \
     -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOBJSLAM_BUILD_TESTS=OFF > "$BUILD/configure.log" 2>&1; then
  cat "$BUILD/configure.log"
  exit 1
fi

targets=()
for f in sim/fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
cmake --build "$BUILD" -j "$JOBS" --target "${targets[@]}" || { echo "fuzz: build of ${targets[*]} failed"; exit 1; }

# Each fuzzer is one process on one core: JOBS of them run at a time, each
# for the full SECONDS_PER of wall-clock time; the results print in order.
run_one() {  # target -> $BUILD/$t.log, exit status of the fuzzer in $BUILD/$t.rc
  local t=$1 kind=${1#fuzz_}
  local corpus="$BUILD/corpus/$kind"
  mkdir -p "$corpus" "$BUILD/artifacts/$kind"
  [ -d "sim/fuzz/corpus/$kind" ] && cp -n sim/fuzz/corpus/"$kind"/* "$corpus"/ 2>/dev/null
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$BUILD/sim/$t" -max_total_time="$SECONDS_PER" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$BUILD/artifacts/$kind/" -print_final_stats=1 "$corpus" > "$BUILD/$t.log" 2>&1
  echo $? > "$BUILD/$t.rc"
}

failed=()
for ((i = 0; i < ${#targets[@]}; i += JOBS)); do
  batch=("${targets[@]:i:JOBS}")
  for t in "${batch[@]}"; do run_one "$t" & done
  wait
  for t in "${batch[@]}"; do
    echo "=== $t: ${SECONDS_PER}s ==="
    if [ "$(cat "$BUILD/$t.rc")" = 0 ]; then
      grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$BUILD/$t.log" | tail -2
    else
      echo "fuzz: $t FAILED (log: $BUILD/$t.log)"
      tail -40 "$BUILD/$t.log"
      ls "$BUILD/artifacts/${t#fuzz_}/" 2>/dev/null
      failed+=("$t")
    fi
  done
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: failures in ${failed[*]}"
  exit 1
fi
echo "fuzz: all ${#targets[@]} targets ran ${SECONDS_PER}s each without a finding"
