#!/usr/bin/env bash
# [hardening] Local fuzzing campaign (docs/hardening.md): runs the given targets ONE AT A TIME,
# each for FUZZ_SECONDS (default 600) in libFuzzer's fork mode with one worker (-fork=1: a crash,
# leak, timeout or OOM is saved as an artifact and fuzzing goes on), then merges the new
# interesting inputs into tests/fuzz/corpus/<target> (-merge=1: only inputs that add coverage).
#   tests/fuzz/run_campaign.sh [build folder] target...     (build folder: build-asan)
# Logs, artifacts and the unmerged new inputs go to fuzzlogs/ (not committed).
set -uo pipefail
cd "$(dirname "$0")/../.."
build=build-asan
if [[ $# -gt 0 && -d "$1" ]]; then build=$1; shift; fi
secs=${FUZZ_SECONDS:-600}
supp="$PWD/tests/fuzz/sanitizer-suppressions"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1:print_stacktrace=1:strict_string_checks=1:detect_stack_use_after_return=0:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1:suppressions=$supp/ubsan.supp"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export OMP_NUM_THREADS=1
mkdir -p fuzzlogs
for t in "$@"; do
  bin=$build/bin/fuzz_$t
  new=fuzzlogs/new_$t
  art=fuzzlogs/artifacts_$t
  mkdir -p "$new" "$art"
  before=$(ls "tests/fuzz/corpus/$t" | wc -l)
  echo "== $t start $(date -u +%T) corpus $before files" | tee -a fuzzlogs/campaign.log
  start=$(date +%s)
  "$bin" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=${FUZZ_MAX_LEN:-1500} \
    -artifact_prefix="$art/" "$new" "tests/fuzz/corpus/$t" >"fuzzlogs/$t.log" 2>&1
  rc=$?
  end=$(date +%s)
  "$bin" -merge=1 -max_len=${FUZZ_MAX_LEN:-1500} "tests/fuzz/corpus/$t" "$new" >"fuzzlogs/${t}_merge.log" 2>&1
  after=$(ls "tests/fuzz/corpus/$t" | wc -l)
  echo "== $t rc $rc $((end - start)) s, corpus $before -> $after files, artifacts: $(ls "$art" | wc -l)," \
    "last stats: $(grep -E '^#[0-9]+' "fuzzlogs/$t.log" | tail -1)" | tee -a fuzzlogs/campaign.log
done
