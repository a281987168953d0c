#include "cli/limits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/log.h"

namespace tagforge::cli {

namespace {
std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
}  // namespace

void checkDirectionCount(size_t nTheta, size_t nPhi, double maxDirections) {
  const double n = static_cast<double>(nTheta) * static_cast<double>(nPhi);
  if (n > maxDirections)
    throw InputError("--max-directions", "",
                     std::to_string(nTheta) + " theta x " + std::to_string(nPhi) + " phi values = " + sci(n) +
                         " directions exceed the limit of " + sci(maxDirections) +
                         "; use coarser --theta / --phi steps, or raise the limit with --max-directions");
}

void checkPoFacetCount(const geometry::Mesh& mesh, double facetSize, double maxFacets) {
  // Bisection until every edge is <= facetSize: about (longest edge / facetSize)^2 pieces each.
  double n = 0;
  for (size_t t = 0; t < mesh.numTriangles(); ++t) {
    double longest = 0;
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (mesh.corner(t, k) - mesh.corner(t, (k + 1) % 3)).norm());
    n += std::max(1.0, std::pow(longest / facetSize, 2));
  }
  if (n > maxFacets)
    throw InputError("--max-facets", "",
                     "PO would split the mesh into about " + sci(n) + " facets of " + sci(facetSize * 1e3) +
                         " mm, above the limit of " + sci(maxFacets) +
                         "; lower the frequency, check the mesh units (--units mm), or raise the limit with --max-facets");
}

bool warnIfImplausiblyLarge(const std::string& file, const geometry::Mesh& mesh, double maxFreq_hz,
                            double raysPerLambda) {
  if (mesh.empty() || !(maxFreq_hz > 0)) return false;
  const double size = mesh.bbox().diagonal().norm();
  const double lambda = 299792458.0 / maxFreq_hz;
  if (!(size > 5.0 && size > 1000.0 * lambda)) return false;
  const double rays = std::pow(size * raysPerLambda / lambda, 2);
  log::warn(file + ": the mesh is " + sci(size) + " m across (" + sci(size / lambda) +
            " wavelengths): about " + sci(rays) +
            " SBR rays per direction. Implausibly large for a tag: was the file written in millimetres? "
            "Then pass --units mm");
  return true;
}

bool warnIfImplausibleTagSize(const std::string& file, const geometry::Mesh& mesh, const std::string& unitName,
                              const std::string& unitFlag) {
  if (mesh.empty()) return false;
  const double size = mesh.bbox().diagonal().norm();
  if (size > 10.0) {
    log::warn(file + ": read in " + unitName + ", the mesh is " + sci(size) +
              " m across: implausibly large for a tag. Was the file written in millimetres? Then pass " + unitFlag + " mm");
    return true;
  }
  if (size < 0.5e-3) {
    log::warn(file + ": read in " + unitName + ", the mesh is " + sci(size) +
              " m across: implausibly small for a tag. Was the file written in metres? Then pass " + unitFlag + " m");
    return true;
  }
  return false;
}

}  // namespace tagforge::cli
