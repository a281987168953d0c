// [hardening] Fuzz target: the mesh importer (assimp through geometry::readMesh). The first byte
// picks the file extension (assimp chooses the importer from it and the content) and the unit:
// byte % 6 -> stl obj ply glb 3mf off, (byte / 6) % 2 -> m or mm; the rest is the file. What
// imports must be finite and pass the edge report and the weld.
// The import runs in-process (MeshImportIsolation::InProcess: coverage feedback needs assimp's
// work in this process). Debian 12's assimp 5.2 abort()s (ai_assert) on some corrupted 3MF zips
// and malformed OFF files, which takes this process down: run it in libFuzzer's fork mode
// (-fork=1 -ignore_crashes=1) and classify the artifacts with tests/fuzz/classify_crashes.sh
// (docs/hardening.md). tagforge itself imports in a child process, where such an abort is an
// InputError (exit 2).
#include <string>

#include "fuzz_common.h"
#include "geometry/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tagforge;
  if (size < 1) return 0;
  static const char* const kExt[] = {"stl", "obj", "ply", "glb", "3mf", "off"};
  const std::string name = std::string("mesh.") + kExt[data[0] % 6];
  const std::string path = fuzz::writeTemp(name, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  fuzz::expectInputErrorOnly("mesh", [&] {
    geometry::Mesh m = geometry::readMesh(path, (data[0] / 6) % 2 ? 1e-3 : 1.0,
                                          geometry::MeshImportIsolation::InProcess);
    for (const auto& v : m.vertices)
      if (!v.allFinite()) {
        std::fprintf(stderr, "fuzz mesh: non-finite vertex\n");
        std::abort();
      }
    (void)m.edgeReport();
    (void)m.area();
    (void)m.signedVolume();
  });
  return 0;
}
