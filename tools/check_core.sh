#!/usr/bin/env bash
# Static checks of the core libraries of a (cross) build folder:
#  - no OpenCV or libcamera symbol, no exception throw, no RTTI;
#  - operator new referenced only by the two init() allocations
#    (System::init -> pipeline/system.cpp, Solver::init -> solver/solver.cpp).
# The per-frame path is proven allocation-free at run time by
# tests/core/test_system.cpp and tests/core/test_alloc_solver.cpp.
set -euo pipefail
BUILD=${1:?usage: check_core.sh BUILD_DIR [nm]}
NM=${2:-nm}
fail=0
for lib in "$BUILD"/core/libobjslam_*.a "$BUILD"/hal/libobjslam_hal.a; do
  [ -f "$lib" ] || continue
  bad=$($NM -C -A -u "$lib" 2>/dev/null | grep -E "cv::|libcamera::|__cxa_throw|__cxa_allocate_exception|typeinfo for|__dynamic_cast" || true)
  if [ -n "$bad" ]; then
    echo "check_core: forbidden symbols in $lib:"; echo "$bad"; fail=1
  fi
  news=$($NM -C -A -u "$lib" 2>/dev/null | grep -E "operator new" | grep -vE "(system|solver)\.cpp\.o" || true)
  if [ -n "$news" ]; then
    echo "check_core: operator new outside the init allocations in $lib:"; echo "$news"; fail=1
  fi
done
[ $fail -eq 0 ] && echo "check_core: $BUILD core libraries: no OpenCV/libcamera/exception/RTTI symbols; operator new only in System::init / Solver::init"
exit $fail
