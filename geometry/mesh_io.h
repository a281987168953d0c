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

// Where assimp runs (docs/hardening.md, "Crash isolation of the mesh importer").
//  * Child (the default): assimp imports in a forked child process that sends the triangles back
//    through a pipe. assimp 5.2 as Debian builds it abort()s (ai_assert) on some malformed files
//    and may hang or crash on others; in a child any of that becomes an InputError naming the
//    file (exit 2), and the parent's state and earlier outputs are untouched. The child gets
//    TAGFORGE_MESH_IMPORT_TIMEOUT_S seconds (environment, default 300), then SIGKILL and an
//    InputError naming the limit.
//  * InProcess: assimp runs in the calling process (the fuzz target: coverage feedback needs the
//    import in-process; an assimp abort then takes the process down).
// Both give bit-identical meshes (the child sends the doubles and indices as they are).
enum class MeshImportIsolation { Child, InProcess };

// Reads any assimp-readable file; throws InputError(path, "", ...) when it cannot be read or
// holds no triangles. Coordinates are multiplied by metres_per_unit; vertices welded.
Mesh readMesh(const std::string& path, double metres_per_unit = 1.0,
              MeshImportIsolation isolation = MeshImportIsolation::Child);

}  // namespace tagforge::geometry
