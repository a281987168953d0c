#!/usr/bin/env bash
# The main job on the bundled example (the MilliSign 8-bit tag): install the Debian packages,
# build, write the EM surface and the fabrication solid, and print the tag's summary.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
tf=build/bin/tagforge
$tf mesh examples/millisign_8bit.json -o out/millisign_8bit.stl
$tf mesh examples/millisign_8bit.json --solid --units mm -o out/millisign_8bit_solid_mm.stl
$tf mesh examples/millisign_8bit.json -o out/millisign_8bit.glb
$tf info examples/millisign_8bit.json --solid
echo "outputs in out/: EM surface (metres) millisign_8bit.stl/.glb, fabrication solid (mm) millisign_8bit_solid_mm.stl" >&2
