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
# Design from requirements (MilliSign Sec. 5): parameters with reasons, meshes, maps, trade-offs.
$tf design examples/requirements_millisign.json -o out/design
# Elevation cut of the tag's monostatic RCS at 79 GHz (SBR, 10 rays per wavelength).
$tf rcs examples/millisign_8bit.json --freq 79GHz --theta 0:90:1 --phi 0 --pol VV,HH -o out/millisign_8bit_rcs_phi0.csv
echo "outputs in out/: EM surface (metres) millisign_8bit.stl/.glb, fabrication solid (mm) millisign_8bit_solid_mm.stl," \
     "RCS map millisign_8bit_rcs_phi0.csv (+ .json sidecar), design/ (design.json, tag.json, meshes, maps)" >&2
