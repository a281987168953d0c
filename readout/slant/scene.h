#pragma once
// The slant-range scene: radar pose, tags (each CR a point scatterer at its corner), flat '0'
// cells, clutter (points, PO plates, distributed ground), atmosphere.
//
// World frame = the tag frame of the scene's first tag (CONVENTIONS.md, Frames). The radar frame
// has axes h (azimuth axis of the virtual array), e (elevation axis) and b (boresight); columns
// of worldFromRadar. By default the boresight points at the look-at point (the first tag's
// centre) and h is horizontal: h = normalize(z x b), e = b x h... (so h x e = b).
//
// Scene JSON (`--scene`), every key optional:
// | key                        | unit  | default        | valid range / meaning                           |
// |----------------------------|-------|----------------|-------------------------------------------------|
// | look_at                    | m     | first tag's centre | [x, y, z]: the boresight aims here          |
// | boresight_offset           | deg   | [0, 0]         | [e, h] rotation of the boresight off look_at, |.| <= 90 |
// | velocity                   | m/s   | [0, 0, 0]      | radar velocity in the world frame, |v| <= 100   |
// | polarization               | -     | "VV"           | "VV" | "HH" (radar's e or h axis)              |
// | weather                    | -     | "clear"        | "clear" | "fog" (2 dB/100 m) | "heavy_rain" (3.2 dB/100 m) |
// | atmospheric_loss           | dB/m  | from weather   | [0, 1] one-way specific attenuation (MilliSign 7.3.3) |
// | noise                      | -     | true           | thermal noise k T B_n F per complex sample      |
// | tags[i].spec               | -     | -              | cr_array_tag spec object or a path (relative to the scene file) |
// | tags[i].transform          | -     | identity       | worldFromTag: {"rotate_deg", "translate"}       |
// | points[i].position         | m     | -              | [x, y, z] clutter point scatterer               |
// | points[i].rcs              | dBsm  | -              | [-100, 60] dBsm (a number is m^2)               |
// | plates[i].centre           | m     | -              | [x, y, z] PEC plate (PO, split into cells)      |
// | plates[i].normal, .u       | -     | -              | unit normal, in-plane width direction           |
// | plates[i].width, .height   | m     | -              | (0, 50 m]                                       |
// | plates[i].cell             | m     | 0.1 m          | [5 mm, 1 m] PO sub-plate size                   |
// | ground.surface             | -     | -              | "sand" | "grass" | "asphalt" | "water" | "metal" (readout/hardware/ground.h) |
// | ground.gamma               | dB    | from surface   | [-80, 0]: sigma0 = gamma cos(theta_i)           |
// | ground.extent              | m     | 4 m            | (0, 40 m]: square patch centred on look_at      |
// | ground.cell                | m     | 0.05 m         | [5 mm, 1 m]; cells = (extent/cell)^2 <= 200000  |
// | ground.seed                | -     | 7              | speckle seed (complex Gaussian cell amplitudes) |
//
// Ground gamma (constant-gamma model, W band): the table and its sources are in
// readout/hardware/ground.h (grass -10 dB, sand -15 dB, asphalt -20 dB, water -30 dB, metal -40 dB).
// The ground bounce of the tag's CRs is the radar's "impairments.ground" block (sceneScatterers).
#include <complex>
#include <memory>
#include <mutex>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/json_reader.h"
#include "em/types.h"
#include "geometry/generators.h"
#include "readout/hardware/impairments.h"

namespace tagforge::em {
class RcsMap;
class Solver;
}

namespace tagforge::readout {

struct RadarParams;
using Vec3 = Eigen::Vector3d;
using cd = std::complex<double>;

// Complex monostatic amplitudes of one CR unit (corner at the origin, mounted as in the tag)
// for a look direction in the tag frame.
class CrAmplitudeModel {
 public:
  virtual ~CrAmplitudeModel() = default;
  virtual em::Amplitudes amplitude(const em::Direction& look, double freq_hz) const = 0;
  virtual std::string describe() const = 0;
};

// From an RCS map of the mounted CR unit (complex s interpolated; VV/HH/VH/HV as present).
std::shared_ptr<CrAmplitudeModel> mapCrModel(std::shared_ptr<const em::RcsMap> map, std::string path);
// From SBR of the mounted CR unit, solved on demand per look direction (cached; thread-safe).
std::shared_ptr<CrAmplitudeModel> sbrCrModel(const geometry::CrArrayParams& p, double rays_per_lambda = 10.0);
// The same from any mesh of one CR in the mounted frame (a perturbed CR, readout/hardware/tag_as_built.h).
std::shared_ptr<CrAmplitudeModel> sbrCrModelFromMesh(geometry::Mesh mesh, double rays_per_lambda = 10.0);

struct SceneTag {
  std::string name;
  geometry::CrArrayParams cr;
  Eigen::Affine3d worldFromTag = Eigen::Affine3d::Identity();
  std::shared_ptr<CrAmplitudeModel> model;
  bool flat_zero_cells = true;  // each '0' slot a flat PO plate cell d_x x (tag width)
};

struct PointClutter {
  Vec3 position = Vec3::Zero();
  double rcs_m2 = 0.0;
};

struct PlateClutter {
  Vec3 centre = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  Vec3 u = Vec3::UnitX();  // width direction (in the plate)
  double width = 0.0, height = 0.0, cell = 0.1;
};

struct GroundClutter {
  std::string surface = "custom";
  double gamma = 0.0;      // linear
  double extent = 4.0;     // m
  double cell = 0.05;      // m
  uint64_t seed = 7;
};

struct Scene {
  std::vector<SceneTag> tags;
  std::vector<PointClutter> points;
  std::vector<PlateClutter> plates;
  std::optional<GroundClutter> ground;
  std::optional<Vec3> look_at;            // default: first tag's centre
  double boresight_offset_e = 0.0, boresight_offset_h = 0.0;  // rad
  Vec3 velocity = Vec3::Zero();
  em::Pol pol = em::Pol::VV;
  std::string weather = "clear";
  double atmospheric_loss_db_per_m = 0.0;  // one-way
  bool noise = true;
};

// Gamma (linear) of a named ground surface; throws std::invalid_argument for an unknown name.
double groundGamma(const std::string& surface);
// One-way specific attenuation (dB/m) of a named weather; throws for an unknown name.
double weatherLoss(const std::string& weather);

// Reads a scene JSON file (table above); tags' specs are parsed with geometry::parseSpec.
// Unknown keys are InputErrors with their pointer.
Scene parseScene(const Json& j, const std::string& file);
Scene loadScene(const std::string& path);

struct RadarPose {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Eigen::Matrix3d worldFromRadar = Eigen::Matrix3d::Identity();  // columns h, e, b
  Vec3 h() const { return worldFromRadar.col(0); }
  Vec3 e() const { return worldFromRadar.col(1); }
  Vec3 b() const { return worldFromRadar.col(2); }
};

// The radar at spherical (r, theta, phi) about the world origin, boresight at look_at (turned by
// the offsets), h horizontal.
RadarPose radarPoseAt(double r, double theta, double phi, const Vec3& look_at, double offset_e = 0.0,
                      double offset_h = 0.0);
Vec3 sceneLookAt(const Scene& s);
// Direction (rad) of a world point as the radar sees it: azimuth atan2(u.h, u.b), elevation asin(u.e).
void azimuthElevation(const RadarPose& pose, const Vec3& point, double* az, double* el);

// One point scatterer of the scene with its complex monostatic amplitude s (sigma = |s|^2) for
// the radar's polarization at the current pose; truth labels for evaluation.
struct Scatterer {
  Vec3 position = Vec3::Zero();
  cd s = 0.0;
  int tag = -1;   // scene tag index, -1 for clutter
  int bit = -1;   // bit slot (tags)
  int row = -1;   // CR row, -1 for a flat '0' cell
};

// The radar's one-way pattern gain (linear) toward `target` from an antenna at `from`.
double patternGainToward(const RadarParams& radar, const RadarPose& pose, const Vec3& target, const Vec3& from);

// Every scatterer for this pose (amplitudes at freq_hz, the centre frequency). With `imp` (the
// radar's impairments): the "tag" block scales each CR by its roughness loss and self-occlusion
// (readout/hardware/tag_as_built.h); the "ground" block adds, for a scene with a named ground
// surface, each CR's double ground bounce by the image method (readout/hardware/ground.h): a
// scatterer at the CR's mirror image below the ground plane with s' = Gamma(psi)^2 s_CR(toward
// the image radar). The single-bounce cross paths (radar -> CR -> ground -> radar) need the CR's
// bistatic return between directions 2 psi apart, outside a trihedral's ~lambda/a retro lobe
// for psi > ~5 deg, and are left out.
std::vector<Scatterer> sceneScatterers(const Scene& scene, const RadarPose& pose, double freq_hz,
                                       const hardware::Impairments* imp = nullptr);

// Monostatic PO amplitude of a PEC rectangular plate (centre c, normal n, width w along u,
// height h along n x u) for a radar at `radar`, phase referenced to c:
//   s = -j (2 sqrt(pi) / lambda) A |cos(theta_i)| sinc(k w u.r) sinc(k h v.r),
// the same for VV and HH and no cross-polar term (monostatic PO of a flat plate: p.J is
// (p.q) cos(theta_i) for any p, q normal to the line of sight). Zero from behind (n.r < 0).
cd platePoAmplitude(const Vec3& c, const Vec3& n, const Vec3& u, double w, double h, const Vec3& radar,
                    double freq_hz);

}  // namespace tagforge::readout
