#!/usr/bin/env bash
# MilliSign Fig. 3 at 79 GHz: linear Van Atta array vs conventional vs elongated trihedral of the
# same surface area (1853.8 mm^2, the elongated CR 23 / 23 / 69.1 mm). Prints the table on stderr,
# the JSON summary to out/compare/summary.json, and the three RCS maps into out/compare/.
# Run from the repository root after the README's set-up (build/bin/tagforge). About 30 s.
set -euo pipefail
cd "$(dirname "$0")/.."
TAGFORGE=${TAGFORGE:-build/bin/tagforge}
mkdir -p out/compare
"$TAGFORGE" compare --freq 79GHz -o out/compare --json > out/compare/summary.json
echo "summary: out/compare/summary.json; maps: out/compare/{vaa-linear,cr-conventional,cr-millisign}.csv" >&2
