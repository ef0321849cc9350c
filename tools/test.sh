#!/usr/bin/env bash
# Sets up, builds and runs every test suite:
#   1. native (Release) - all suites;
#   2. native under AddressSanitizer + UndefinedBehaviorSanitizer - all suites;
#   3. aarch64 cross build - core, hal, io, sim_io and golden suites, run by CTest
#      under qemu-aarch64 against the same golden files.
#   4. libFuzzer on the text/JSON parsers for a bounded time (tools/fuzz.sh).
# Exit status is non-zero when any suite fails.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
JOBS=${JOBS:-$(nproc)}
BUILD=${OBJSLAM_BUILD_ROOT:-$ROOT/build}
export CCACHE_DIR=${CCACHE_DIR:-$BUILD/.ccache}
mkdir -p "$BUILD"

bash tools/setup.sh

step() { echo; echo "=== $* ==="; }
# A new build folder is configured for Ninja (it keeps both cores busy across
# targets: a suite compiles while the libraries it links still build); one
# configured before keeps its generator.
gen() { [ -f "$1/CMakeCache.txt" ] || ! command -v ninja > /dev/null || echo "-GNinja"; }

step "native build (Release)"
cmake -S . -B "$BUILD/native" $(gen "$BUILD/native") -DCMAKE_BUILD_TYPE=Release > "$BUILD/native.configure.log" 2>&1 || { cat "$BUILD/native.configure.log"; exit 1; }
cmake --build "$BUILD/native" -j "$JOBS"
step "native tests"
ctest --test-dir "$BUILD/native" --output-on-failure -j "$JOBS"

step "sanitizer build (ASan + UBSan)"
# -O1 -g1 (line tables): the sanitizers' recommended level, and half the
# compile time of -O2 -g, which made this build the longest stage of CI
# (24 of 40 minutes; solver.cpp alone 177 s vs 93 s, measured). Only the test
# suites and what they link are built here: the apps and benchmarks are not run.
cmake -S . -B "$BUILD/asan" $(gen "$BUILD/asan") -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DOBJSLAM_SANITIZE=ON > "$BUILD/asan.configure.log" 2>&1 || { cat "$BUILD/asan.configure.log"; exit 1; }
cmake --build "$BUILD/asan" -j "$JOBS" --target objslam_tests
step "sanitizer tests"
# alloc_dealloc_mismatch=0: several suites replace operator new/delete with
# counting versions on malloc/free (the allocation-free proofs); LSan
# suppressions cover third-party libraries only (tools/lsan.supp).
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:alloc_dealloc_mismatch=0 \
LSAN_OPTIONS=suppressions=$ROOT/tools/lsan.supp:fast_unwind_on_malloc=0 \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$BUILD/asan" --output-on-failure -j "$JOBS" -LE nosan

step "fuzzing the CSV/JSON/TUM/PGM parsers (libFuzzer, 15 s each)"
FUZZ_BUILD_DIR="$BUILD/fuzz" JOBS="$JOBS" bash tools/fuzz.sh 15

step "aarch64 cross build (core, hal, io, sim_io, golden)"
cmake -S . -B "$BUILD/aarch64" $(gen "$BUILD/aarch64") -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-linux-gnu.cmake -DCMAKE_BUILD_TYPE=Release > "$BUILD/aarch64.configure.log" 2>&1 || { cat "$BUILD/aarch64.configure.log"; exit 1; }
cmake --build "$BUILD/aarch64" -j "$JOBS"
bash tools/check_core.sh "$BUILD/aarch64" aarch64-linux-gnu-nm
step "aarch64 tests under qemu-aarch64"
ctest --test-dir "$BUILD/aarch64" --output-on-failure -j "$JOBS"
echo
echo "all suites passed: native, native ASan+UBSan, fuzzers, aarch64 under qemu"
