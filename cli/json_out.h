#pragma once
// The --json objects and human summaries shared by subcommands.
#include <optional>
#include <string>

#include "core/json_reader.h"
#include "geometry/mesh.h"
#include "geometry/solid.h"
#include "geometry/spec.h"

namespace tagforge::cli {

// {"triangles", "area_m2", "bbox_min_m", "bbox_max_m", "closed", "volume_m3", "mass_kg", "parts"}.
// volume and mass are null for an open surface; density (kg/m^3) gives the mass of a closed one.
Json meshSummaryJson(const geometry::Mesh& mesh, double density, const geometry::SolidReport* solid);
// Facts about the spec beyond the mesh (CR count, footprint, VAA pair table, ...), or null.
Json specFactsJson(const geometry::Spec& spec);
// Human-readable lines for stderr.
std::string meshSummaryText(const Json& summary);
std::string specFactsText(const Json& facts);

// Prints one JSON object on stdout.
void printJson(const Json& j);

}  // namespace tagforge::cli
