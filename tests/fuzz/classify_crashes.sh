#!/usr/bin/env bash
# [hardening] Classifies the mesh fuzz target's artifacts (docs/hardening.md). Each one must be
#   1) a failure inside assimp: replayed by the in-process fuzz binary, the innermost frame of its
#      stack outside the sanitizer runtime, libc and libstdc++ is in libassimp (an ai_assert
#      abort, a segfault or a hang in the importer), and
#   2) harmless through the isolated CLI path: `tagforge mesh FILE -o out.stl` gives exit 2 (the
#      child process absorbs it) with "error: FILE: ...".
# Anything else (a stack without libassimp, another exit code) is a bug in tagforge: exit 1.
# One line per artifact, then the distinct signatures (the ai_assert, else the first libassimp frame). With --keep, one
# reproducer per new signature is copied to tests/fuzz/known/assimp_fuzz_<n>_<kind>_<ext>.
#   tests/fuzz/classify_crashes.sh [--keep] ARTIFACT_DIR [FUZZ_BIN] [TAGFORGE_BIN]
set -uo pipefail
cd "$(dirname "$0")/../.."
keep=0
if [[ ${1:-} == --keep ]]; then keep=1; shift; fi
dir=${1:?artifact folder}
fuzz=${2:-build-asan/bin/fuzz_mesh}
cli=${3:-build/bin/tagforge}
ext=(stl obj ply glb 3mf off)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
supp="$PWD/tests/fuzz/sanitizer-suppressions"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
bad=0
declare -A sigfile siglabel
for f in "$dir"/*; do
  [[ -f $f ]] || continue
  # 1) the in-process stack
  timeout 60 "$fuzz" -timeout=20 -rss_limit_mb=2048 "$f" >"$tmp/replay.txt" 2>&1
  replay_rc=$?
  # The innermost frame of the first stack that is either assimp's or ours (tagforge code, the
  # fuzz target): it must be assimp's (runtime, libc, allocator frames in between are skipped).
  top=$(awk '/^ +#0 /{n++} n==1 && /^ +#[0-9]+ /' "$tmp/replay.txt" |
        grep -E 'libassimp|tagforge::|/tests/fuzz/|/geometry/|/core/' | head -1)
  assimp_frame=$(grep -oE 'libassimp\.so[.0-9]*\+0x[0-9a-f]+' <<<"$top")
  kind=$(grep -m1 -oE 'ERROR: (libFuzzer|AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer): [A-Za-z-]+( [a-z-]+)?' "$tmp/replay.txt" | sed 's/ERROR: //')
  assert=$(grep -m1 -oE 'ai_assert failure in .*|Assertion .* failed' "$tmp/replay.txt" | head -c 160)
  # 2) the CLI
  e=${ext[$(( $(head -c1 "$f" | od -An -tu1) % 6 ))]}
  in="$tmp/input.$e"
  tail -c +2 "$f" >"$in"
  rm -f "$tmp/out.stl"
  TAGFORGE_MESH_IMPORT_TIMEOUT_S=${CLI_IMPORT_TIMEOUT_S:-30} timeout 120 "$cli" mesh "$in" -o "$tmp/out.stl" >"$tmp/cli_out.txt" 2>"$tmp/cli_err.txt"
  cli_rc=$?
  msg=$(grep -m1 '^error: ' "$tmp/cli_err.txt" | sed "s|$tmp/||" | head -c 200)
  verdict=ok
  if [[ $replay_rc -eq 0 ]]; then verdict="does-not-reproduce"; fi
  if [[ -z $assimp_frame && $replay_rc -ne 0 ]]; then verdict="NOT-IN-ASSIMP (top frame: $(sed -E 's/^ +//' <<<"$top" | head -c 200))"; bad=1; fi
  if [[ $cli_rc -ne 2 || -e $tmp/out.stl ]]; then verdict="CLI-EXIT-$cli_rc"; bad=1; fi
  echo "$(basename "$f") .$e [$kind] $verdict: replay rc $replay_rc, cli rc $cli_rc, ${assert:+$assert, }frame: ${assimp_frame:-none}; cli: $msg"
  # The signature: assimp's assert (file, line, expression), else the innermost libassimp frame.
  # A hang is interrupted at a random point: one signature for all of them.
  if [[ $(basename "$f") == timeout-* ]]; then sig="hang (timeout)"; else sig=${assert:-${assimp_frame:-none}}; fi
  if [[ $sig == hang* ]]; then label=hang; elif [[ -n $assert ]]; then label=ai_assert;
  elif [[ $kind == *SEGV* ]]; then label=segv; else label=crash; fi
  [[ -n ${sigfile[$sig]:-} ]] || { sigfile[$sig]=$f; siglabel[$sig]=${label}_$e; }
done
echo "-- distinct signatures (ai_assert, else first libassimp frame):"
n=$(ls tests/fuzz/known | grep -c '^assimp_fuzz_')
for sig in "${!sigfile[@]}"; do
  echo "$sig   e.g. $(basename "${sigfile[$sig]}")"
  if [[ $keep -eq 1 && $sig != none ]]; then
    dup=0
    for k in tests/fuzz/known/*; do cmp -s "${sigfile[$sig]}" "$k" && dup=1; done
    if [[ $dup -eq 0 ]]; then
      n=$((n + 1))
      cp "${sigfile[$sig]}" "tests/fuzz/known/assimp_fuzz_${n}_${siglabel[$sig]}"
      echo "   kept as tests/fuzz/known/assimp_fuzz_${n}_${siglabel[$sig]}"
    fi
  fi
done
exit $bad
