#include "em/embree_scene.h"

#include <embree3/rtcore.h>

#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/log.h"

namespace tagforge::em {

namespace {

void onEmbreeError(void*, RTCError code, const char* message) {
  if (code == RTC_ERROR_NONE) return;
  log::error(std::string("embree: error ") + std::to_string(static_cast<int>(code)) + ": " + (message ? message : ""));
}

// The process-wide device, created once. Embree devices are thread safe.
RTCDevice device() {
  static RTCDevice dev = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) throw InternalError("embree: cannot create a device (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
    rtcSetDeviceErrorFunction(d, onEmbreeError, nullptr);
    return d;
  }();
  return dev;
}

constexpr size_t kChunk = 256;  // rays per stream call (stack buffers)

void fillRay(RTCRay& r, const RayQuery& q, unsigned id) {
  r.org_x = q.org.x();
  r.org_y = q.org.y();
  r.org_z = q.org.z();
  r.tnear = q.tnear;
  r.dir_x = q.dir.x();
  r.dir_y = q.dir.y();
  r.dir_z = q.dir.z();
  r.time = 0.0f;
  r.tfar = q.tfar;
  r.mask = 0xffffffffu;
  r.id = id;
  r.flags = 0;
}

}  // namespace

struct EmbreeScene::Impl {
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

EmbreeScene::EmbreeScene(const geometry::Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  TF_CHECK(!mesh.empty());
  RTCDevice dev = device();
  impl_->scene = rtcNewScene(dev);
  // Robust mode: rays through shared edges and vertices never slip between triangles.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), mesh.numVertices()));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.numTriangles()));
  if (!v || !idx) throw InternalError("embree: cannot allocate geometry buffers");
  for (size_t i = 0; i < mesh.numVertices(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
  for (size_t t = 0; t < mesh.numTriangles(); ++t)
    for (int k = 0; k < 3; ++k) idx[3 * t + k] = mesh.triangles[t][k];
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  const RTCError err = rtcGetDeviceError(dev);
  if (err != RTC_ERROR_NONE) throw InternalError("embree: scene build failed (error " + std::to_string(err) + ")");
  numTriangles_ = mesh.numTriangles();
}

EmbreeScene::~EmbreeScene() = default;

void EmbreeScene::intersect(const RayQuery* rays, RayResult* hits, size_t n, bool coherent) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(16) RTCRayHit buf[kChunk];
  for (size_t base = 0; base < n; base += kChunk) {
    const size_t m = std::min(kChunk, n - base);
    for (size_t i = 0; i < m; ++i) {
      RTCRayHit& rh = buf[i];
      fillRay(rh.ray, rays[base + i], static_cast<unsigned>(i));
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect1M(impl_->scene, &ctx, buf, static_cast<unsigned>(m), sizeof(RTCRayHit));
    for (size_t i = 0; i < m; ++i) {
      RayResult& r = hits[base + i];
      if (buf[i].hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        r.prim = kNoHit;
        r.t = 0.0f;
      } else {
        r.prim = buf[i].hit.primID;
        r.t = buf[i].ray.tfar;
      }
    }
  }
}

void EmbreeScene::occluded(const RayQuery* rays, uint8_t* out, size_t n, bool coherent) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(16) RTCRay buf[kChunk];
  for (size_t base = 0; base < n; base += kChunk) {
    const size_t m = std::min(kChunk, n - base);
    for (size_t i = 0; i < m; ++i) {
      fillRay(buf[i], rays[base + i], static_cast<unsigned>(i));
    }
    rtcOccluded1M(impl_->scene, &ctx, buf, static_cast<unsigned>(m), sizeof(RTCRay));
    // Embree marks an occluded ray by setting tfar to -inf.
    for (size_t i = 0; i < m; ++i) out[base + i] = buf[i].tfar < 0.0f ? 1 : 0;
  }
}

const char* EmbreeScene::version() { return RTC_VERSION_STRING; }

}  // namespace tagforge::em
