#pragma once
// The design folder `tagforge design -o OUTDIR` writes (also tagforge.design(output_dir=) in
// Python): one function, so every front end writes the same files. Every file atomically.
//   design.json      every parameter with its reason and evidence
//   tag.json         the chosen tag as a cr_array_tag spec
//   tag_surface.stl  EM surface (metres), tag_solid_mm.stl fabrication solid (millimetres)
//   tradeoff.json    the CR-size curve (MilliSign Fig. 5b) and the s1 trade-off (Fig. 5d)
//   tag_rcs.csv/json RCS map of the whole tag over the required read region (SBR, 5-deg grid)
//   cr_rcs.csv/json  RCS map of one mounted CR over the region (the n_y step's input)
//   s1_sweep/        the side-ratio step's SBR maps per candidate (Fig. 5c/5d inputs):
//                    s1_<s1>_tilt_<deg>_{theta,phi,region}.csv/json
//   layout.svg/.dxf  dimensioned top view for the workshop, bom.json bill of materials (fab_layout.h)
// (report.html is added by the callers from report/, which sits above this layer.)
#include <string>

#include "design/design.h"

namespace tagforge::design {

// Creates outdir (after the design succeeded) and writes the files above. The requirements'
// file (d.requirements.file) is hashed into the maps' sidecars when it is a regular file.
void writeDesignFolder(const Design& d, const std::string& outdir);

}  // namespace tagforge::design
