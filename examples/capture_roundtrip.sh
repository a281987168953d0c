#!/usr/bin/env bash
# Simulated IF out and back in (docs/readout-capture.md): the 11000101 MilliSign tag at 12.6 m,
# theta 45 deg, as a TI DCA1000 capture (+ .cfg) and as a neutral .npy cube (+ sidecar), an fsk
# scenario as an EVAL-TINYRAD MAT-file; each capture is then read back through the readout engines,
# which decode it as the direct simulation does. Files go to out/capture/.
# Run from the repository root after the README's set-up (build/bin/tagforge). About 10 s.
set -euo pipefail
cd "$(dirname "$0")/.."
TAGFORGE=${TAGFORGE:-build/bin/tagforge}
OUT=out/capture
mkdir -p "$OUT"
TAG=examples/millisign_8bit.json
AT="--at 12.6,45,0"
"$TAGFORGE" simulate "$TAG" $AT --frames 4 --seed 2 --write-capture "$OUT/millisign.bin" --format ti
"$TAGFORGE" simulate "$TAG" $AT --frames 4 --seed 2 --write-capture "$OUT/millisign.npy"
"$TAGFORGE" simulate examples/fsk_range_angle.json --seed 3 --write-capture "$OUT/range_angle.mat" --complex  # 8 m tags: beyond the real IF around their f_m
"$TAGFORGE" readout slant "$TAG" $AT --frames 4 --seed 2                       # direct
"$TAGFORGE" readout slant "$TAG" $AT --capture "$OUT/millisign.bin" --radar-config "$OUT/millisign.cfg"
"$TAGFORGE" readout slant "$TAG" $AT --capture "$OUT/millisign.npy"
"$TAGFORGE" readout fsk examples/fsk_range_angle.json --seed 3                  # direct
"$TAGFORGE" readout fsk examples/fsk_range_angle.json --capture "$OUT/range_angle.mat"
echo "captures: $OUT/millisign.{bin,cfg}, $OUT/millisign.{npy,json}, $OUT/range_angle.mat" >&2
