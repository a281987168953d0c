#pragma once
// [hardening] Size limits of the rcs command, checked before anything is allocated, and the
// "mesh in millimetres read as metres" warning (docs/hardening.md).
//
// | flag             | unit | default | meaning                                               |
// |------------------|------|---------|-------------------------------------------------------|
// | --max-directions | -    | 1e6     | theta x phi directions of one sweep                   |
// | --max-rays       | -    | 5e8     | SBR launch grid of one direction (SbrSolver::setMaxRays) |
// | --max-facets     | -    | 5e7     | PO sub-facets (lambda/4 subdivision of the mesh)      |
#include <cstddef>
#include <string>

#include "geometry/mesh.h"

namespace tagforge::cli {

inline constexpr double kDefaultMaxDirections = 1e6;
inline constexpr double kDefaultMaxRays = 5e8;
inline constexpr double kDefaultMaxFacets = 5e7;

// InputError naming --max-directions when nTheta * nPhi exceeds maxDirections.
void checkDirectionCount(size_t nTheta, size_t nPhi, double maxDirections);

// InputError naming --max-facets when subdividing the mesh to facetSize (PO) would exceed
// maxFacets (estimated from the edge lengths, before subdividing).
void checkPoFacetCount(const geometry::Mesh& mesh, double facetSize, double maxFacets);

// Warns (stderr) when the mesh is implausibly large for the frequency: more than 5 m and 1000
// wavelengths across, where the SBR ray count explodes; the usual cause is a file written in
// millimetres read as metres. Returns true when it warned.
bool warnIfImplausiblyLarge(const std::string& file, const geometry::Mesh& mesh, double maxFreq_hz,
                            double raysPerLambda);
// Warns (stderr) when an input mesh file's size is implausible for a tag whatever the frequency:
// over 10 m across (a millimetre file read as metres) or under 0.5 mm (a metre file read as
// millimetres); says which flag sets the input unit. Returns true when it warned.
bool warnIfImplausibleTagSize(const std::string& file, const geometry::Mesh& mesh, const std::string& unitName,
                              const std::string& unitFlag);

}  // namespace tagforge::cli
