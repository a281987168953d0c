// [hardening] Fuzz target: the mesh importer (assimp through geometry::readMesh). The first byte
// picks the file extension (assimp chooses the importer from it and the content), the rest is
// the file; what imports must be finite and pass the edge report and the weld.
// 3MF is left out: Debian 12's assimp 5.2 aborts (ai_assert in ZipArchiveIOSystem.cpp:272) on a
// corrupted zip, a third-party bug we cannot catch (tests/fuzz/known/, docs/hardening.md).
#include <string>

#include "fuzz_common.h"
#include "geometry/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tagforge;
  if (size < 1) return 0;
  static const char* const kExt[] = {"stl", "obj", "ply", "glb", "off"};
  const std::string name = std::string("mesh.") + kExt[data[0] % 5];
  const std::string path = fuzz::writeTemp(name, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  fuzz::expectInputErrorOnly("mesh", [&] {
    geometry::Mesh m = geometry::readMesh(path, (data[0] / 5) % 2 ? 1e-3 : 1.0);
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
