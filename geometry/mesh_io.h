#pragma once
// Mesh files through assimp: binary STL, OBJ, PLY, GLB, 3MF out; anything assimp reads in.
// Mesh files carry no units: metres_per_unit says what one file unit is.
#include <string>

#include "geometry/mesh.h"

namespace tagforge::geometry {

enum class MeshFormat { Stl, Obj, Ply, Glb, ThreeMf };

// From the extension (.stl .obj .ply .glb .3mf, case-insensitive); InputError otherwise.
MeshFormat meshFormatFromPath(const std::string& path);
const char* meshFormatName(MeshFormat f);

// Writes atomically (temporary file + rename). Coordinates are divided by metres_per_unit.
// Part labels are kept where the format can carry them (one assimp mesh/node per part).
void writeMesh(const Mesh& mesh, const std::string& path, double metres_per_unit = 1.0);

// Reads any assimp-readable file; throws InputError(path, "", ...) when it cannot be read or
// holds no triangles. Coordinates are multiplied by metres_per_unit; vertices welded.
Mesh readMesh(const std::string& path, double metres_per_unit = 1.0);

}  // namespace tagforge::geometry
