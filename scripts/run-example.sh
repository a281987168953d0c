#!/usr/bin/env bash
# The main job on the bundled example (the MilliSign 8-bit tag): install the Debian packages,
# build, write the EM surface and the fabrication solid, print the tag's summary, design a tag from
# requirements, compute an RCS cut, and simulate the radar reading the tag.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
tf=build/bin/tagforge
$tf mesh examples/millisign_8bit.json -o out/millisign_8bit.stl
$tf mesh examples/millisign_8bit.json --solid --out-units mm -o out/millisign_8bit_solid_mm.stl
$tf mesh examples/millisign_8bit.json -o out/millisign_8bit.glb
$tf info examples/millisign_8bit.json --solid
# Design from requirements (MilliSign Sec. 5): parameters with reasons, meshes, maps, trade-offs.
$tf design examples/requirements_millisign.json -o out/design
# Elevation cut of the tag's monostatic RCS at 79 GHz (SBR, 10 rays per wavelength).
$tf rcs examples/millisign_8bit.json --freq 79GHz --theta 0:90:1 --phi 0 --pol VV,HH -o out/millisign_8bit_rcs_phi0.csv
# Slant-range readout (MilliSign Sec. 7.2.1): the 8-bit tag from (12.6 m, 45 deg, 0 deg), 32 frames,
# Root-MUSIC + DBSCAN; then the designed tag's readability map over part of the read region.
$tf readout slant examples/millisign_8bit.json --at 12.6,45,0 --frames 32 --json > out/readout_12p6m.json
$tf readout slant out/design/design.json --range 10 --theta 30:60:5 --phi -10:10:5 --frames 16 -o out/design/readability.csv
# Design-rule check of the designed tag, the readout rule included (docs/design.md): every rule
# must pass for the bundled requirements (exit 1 would stop the job here).
$tf check out/design/design.json --junit out/design/rules.xml
# The design report (docs/report.md): one self-contained HTML page with every plot of the design folder.
$tf report out/design -o out/report.html
# Hawkeye HD-FMCW: 100 FSK tags localized in 3-D by three radars in one interrogation.
$tf readout fsk examples/fsk_3d_100_tags.json --json > out/fsk_3d_100_tags.json
echo "outputs in out/: EM surface (metres) millisign_8bit.stl/.glb, fabrication solid (mm) millisign_8bit_solid_mm.stl," \
     "RCS map millisign_8bit_rcs_phi0.csv (+ .json sidecar), design/ (design.json, tag.json, meshes, maps, readability.csv, rules.xml, report.html), report.html, readout_12p6m.json, fsk_3d_100_tags.json" >&2
