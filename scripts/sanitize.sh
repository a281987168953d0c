#!/usr/bin/env bash
# The sanitizer stage of scripts/test.sh (docs/hardening.md): the parsing / I/O / memory test
# executables (TAGFORGE_SANITIZE_SUBSET, tests/CMakeLists.txt) and every fuzz corpus replay, built with
# clang, ASan + UBSan (-O1, frame
# pointers, UB fatal), no benchmarks, no Python module, the libFuzzer targets on; then ctest in
# build-asan/. Tests labelled "slow_sanitized" are excluded here (they run in the normal stage;
# see docs/hardening.md for the list and why).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
start=$(date +%s)
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
san="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
cmake -S . -B build-asan -G Ninja "${launcher[@]}" \
  -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Sanitize \
  -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 -DNDEBUG $san" \
  -DCMAKE_EXE_LINKER_FLAGS_SANITIZE="$san" \
  -DCMAKE_SHARED_LINKER_FLAGS_SANITIZE="$san" \
  -DTAGFORGE_BUILD_BENCH=OFF -DTAGFORGE_BUILD_PYTHON=OFF -DTAGFORGE_BUILD_FUZZ=ON -DTAGFORGE_SANITIZE_SUBSET=ON >/dev/null
cmake --build build-asan -j "$jobs"
built=$(date +%s)

supp="$PWD/tests/fuzz/sanitizer-suppressions"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1:print_stacktrace=1:strict_string_checks=1:detect_stack_use_after_return=0:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1:suppressions=$supp/ubsan.supp"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
# Shorter workloads for the few tests that honour it (docs/hardening.md).
export TAGFORGE_SANITIZED=1
# Slowest under the sanitizers (measured 90-195 s each, docs/hardening.md); they run in the normal stage.
slow='Compare\.|Cli\.DesignWritesTheFolderAndPrintsTheChosenParameters$|Design\.MilliSignExample$|report_render_chromium$|FskProcess\.RangingAccuracyVsCrbOutdoor$|CheckExamples\.|VaaHawkeye\.MeanGainWithPoStructuralMode$|LocalizeMultilaterate\.HawkeyeLayoutCovarianceMatchesMonteCarlo$'
# Not meaningful instrumented (docs/hardening.md): peak RSS under ASan's shadow memory; Open MPI's
# runtime leaks at exit from dlopened components LSan cannot symbolize; the install test links
# the instrumented static libraries into a consumer built without the sanitizer runtime.
moot='Scale\.SweepMemoryDoesNotGrowWithDirections$|Scale\.MpiTwoRanksWriteTheSingleProcessFiles$|tagforge_install_consumer$'
ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE slow_sanitized -E "^($slow|$moot)" --timeout 600
echo "sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s" >&2
