#!/usr/bin/env bash
# Install the Debian packages, build, and run the whole test suite through ctest; then the
# sanitizer stage (docs/hardening.md): the same suite plus the fuzz corpus replays, built with
# clang under AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/.
# TAGFORGE_SKIP_SANITIZERS=1 skips the sanitizer stage (local runs).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j "$jobs"

if [ "${TAGFORGE_SKIP_SANITIZERS:-0}" = "1" ]; then exit 0; fi
bash scripts/sanitize.sh
