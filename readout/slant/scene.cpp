// Slant-range scene: parsing, radar pose and the scatterer list (parameter table in scene.h).
#include "readout/slant/scene.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "core/error.h"
#include "core/units.h"
#include "readout/radar.h"
#include "readout/slant/slant.h"
#include "readout/hardware/ground.h"
#include "readout/hardware/tag_as_built.h"
#include "em/rcs_map.h"
#include "em/sbr.h"
#include "geometry/spec.h"

namespace tagforge::readout {

namespace {

constexpr double kC = 299792458.0;
constexpr double kFabRaysPerLambda = 8.0;  // SBR density of the nominal/perturbed CR pair (their ratio is used)

double sincx(double x) { return std::abs(x) < 1e-12 ? 1.0 : std::sin(x) / x; }

Vec3 readVec3(ObjectReader& r, const std::string& key, Quantity q) {
  const auto t = r.triple(key, q);
  return {t[0], t[1], t[2]};
}

Vec3 readUnit(ObjectReader& r, const std::string& key) {
  const auto t = r.triple(key, Quantity::Dimensionless, true);
  return {t[0], t[1], t[2]};
}

// Look direction (theta, phi) of `radar` seen from `point`, in the frame of worldFromTag.
em::Direction lookInTag(const Eigen::Affine3d& worldFromTag, const Vec3& point, const Vec3& radar) {
  const Vec3 d = worldFromTag.linear().transpose() * (radar - point).normalized();
  em::Direction dir;
  dir.theta = std::acos(std::clamp(d.z(), -1.0, 1.0));
  dir.phi = std::atan2(d.y(), d.x());
  return dir;
}

// Projects the 2x2 tag-frame scattering matrix on the radar's linear polarization.
cd projectPol(const em::Amplitudes& a, const em::Direction& look, const Eigen::Matrix3d& tagFromWorld,
              const Vec3& polWorld) {
  const Vec3 p = tagFromWorld * polWorld;
  const double cv = p.dot(em::thetaHat(look)), ch = p.dot(em::phiHat(look));
  return cv * cv * a[em::Pol::VV] + cv * ch * (a[em::Pol::VH] + a[em::Pol::HV]) + ch * ch * a[em::Pol::HH];
}

class MapModel : public CrAmplitudeModel {
 public:
  MapModel(std::shared_ptr<const em::RcsMap> m, std::string path) : map_(std::move(m)), path_(std::move(path)) {}
  em::Amplitudes amplitude(const em::Direction& look, double freq_hz) const override {
    em::Amplitudes a;
    for (em::Pol p : map_->meta.pols) a[p] = map_->interpolateAmplitude(freq_hz, look.theta, look.phi, p);
    return a;
  }
  std::string describe() const override { return "rcs map " + path_; }

 private:
  std::shared_ptr<const em::RcsMap> map_;
  std::string path_;
};

class SbrModel : public CrAmplitudeModel {
 public:
  SbrModel(const geometry::CrArrayParams& p, double rpl)
      : SbrModel(geometry::makeMountedCr(p.a1, p.a2, p.a3, p.tilt, p.faces), rpl) {}
  SbrModel(geometry::Mesh mesh, double rpl) : mesh_(std::move(mesh)) {
    em::SbrOptions o;
    o.rays_per_lambda = rpl;
    o.threads = 1;  // callers parallelise over look angles
    solver_ = std::make_unique<em::SbrSolver>(mesh_, o);
  }
  em::Amplitudes amplitude(const em::Direction& look, double freq_hz) const override {
    // Cache on a 0.01 deg lattice: the tag's CRs see the radar within a fraction of a degree.
    const auto key = std::make_tuple(std::llround(look.theta * 18000.0 / M_PI), std::llround(look.phi * 18000.0 / M_PI),
                                     std::llround(freq_hz * 1e-3));
    {
      std::lock_guard<std::mutex> lock(mu_);
      auto it = cache_.find(key);
      if (it != cache_.end()) return it->second;
    }
    em::Direction q;
    q.theta = double(std::get<0>(key)) * M_PI / 18000.0;
    q.phi = double(std::get<1>(key)) * M_PI / 18000.0;
    const em::Amplitudes a = solver_->solve(q, std::nullopt, {freq_hz})[0];
    std::lock_guard<std::mutex> lock(mu_);
    cache_.emplace(key, a);
    return a;
  }
  std::string describe() const override { return "sbr (mounted CR unit, solved per look direction)"; }

 private:
  geometry::Mesh mesh_;
  std::unique_ptr<em::SbrSolver> solver_;
  mutable std::mutex mu_;
  mutable std::map<std::tuple<long long, long long, long long>, em::Amplitudes> cache_;
};

}  // namespace

std::shared_ptr<CrAmplitudeModel> mapCrModel(std::shared_ptr<const em::RcsMap> map, std::string path) {
  return std::make_shared<MapModel>(std::move(map), std::move(path));
}
std::shared_ptr<CrAmplitudeModel> sbrCrModel(const geometry::CrArrayParams& p, double rays_per_lambda) {
  return std::make_shared<SbrModel>(p, rays_per_lambda);
}
std::shared_ptr<CrAmplitudeModel> sbrCrModelFromMesh(geometry::Mesh mesh, double rays_per_lambda) {
  return std::make_shared<SbrModel>(std::move(mesh), rays_per_lambda);
}

double groundGamma(const std::string& surface) { return fromDb(hardware::surface(surface).gamma_db); }

double weatherLoss(const std::string& weather) {
  if (weather == "clear") return 0.0;
  if (weather == "fog") return 2.0 / 100.0;          // MilliSign 7.3.3: heavy fog, 1 mg/m^3
  if (weather == "heavy_rain") return 3.2 / 100.0;   // torrential rain, 100 mm/h
  throw std::invalid_argument("unknown weather \"" + weather + "\"; known: \"clear\", \"fog\", \"heavy_rain\"");
}

Scene parseScene(const Json& j, const std::string& file) {
  ObjectReader r(j, file, "");
  Scene s;
  if (r.has("look_at")) s.look_at = readVec3(r, "look_at", Quantity::Length);
  if (const Json* off = r.rawOptional("boresight_offset")) {
    const std::string ptr = r.pointer("boresight_offset");
    if (!off->is_array() || off->size() != 2) throw InputError(file, ptr, "expected [e, h] angles");
    s.boresight_offset_e = ObjectReader::quantityValue((*off)[0], Quantity::Angle, file, jsonPointerChild(ptr, 0));
    s.boresight_offset_h = ObjectReader::quantityValue((*off)[1], Quantity::Angle, file, jsonPointerChild(ptr, 1));
    for (int i = 0; i < 2; ++i)
      if (std::abs(i == 0 ? s.boresight_offset_e : s.boresight_offset_h) > M_PI / 2)
        throw InputError(file, jsonPointerChild(ptr, size_t(i)), "must be within +-90 deg");
  }
  if (r.has("velocity")) {
    s.velocity = readVec3(r, "velocity", Quantity::Dimensionless);
    if (s.velocity.norm() > 100.0) r.fail("velocity", "|v| must be <= 100 m/s");
  }
  const std::string pol = r.string("polarization", "VV");
  if (pol == "VV") s.pol = em::Pol::VV;
  else if (pol == "HH") s.pol = em::Pol::HH;
  else r.fail("polarization", "expected \"VV\" or \"HH\", got \"" + pol + "\"");
  s.weather = r.string("weather", "clear");
  try {
    s.atmospheric_loss_db_per_m = weatherLoss(s.weather);
  } catch (const std::invalid_argument& e) {
    r.fail("weather", e.what());
  }
  s.atmospheric_loss_db_per_m =
      r.quantity("atmospheric_loss", Quantity::Dimensionless, s.atmospheric_loss_db_per_m, Bounds::closed(0.0, 1.0));
  s.noise = r.boolean("noise", true);
  if (const Json* tags = r.rawOptional("tags")) {
    if (!tags->is_array()) r.fail("tags", "expected an array of {\"spec\", \"transform\"} objects");
    for (size_t i = 0; i < tags->size(); ++i) {
      ObjectReader t((*tags)[i], file, jsonPointerChild(r.pointer("tags"), i));
      SceneTag tag;
      tag.name = t.string("name", "tag" + std::to_string(i));
      const Json& sj = t.raw("spec");
      geometry::Spec spec;
      if (sj.is_string()) {
        // Relative to the scene file's folder.
        std::filesystem::path sp(sj.get<std::string>());
        if (!sp.is_absolute() && !std::filesystem::path(file).parent_path().empty())
          sp = std::filesystem::path(file).parent_path() / sp;
        spec = geometry::loadSpec(sp.string());
      } else {
        spec = geometry::parseSpec(sj, file);
      }
      const auto* cr = std::get_if<geometry::CrArrayParams>(&spec.shape);
      if (!cr) t.fail("spec", "the slant-range readout needs a cr_array_tag spec");
      tag.cr = *cr;
      tag.worldFromTag = spec.worldFromShape;
      if (auto xf = t.objectOptional("transform")) tag.worldFromTag = geometry::parseTransform(*xf) * tag.worldFromTag;
      tag.flat_zero_cells = t.boolean("flat_zero_cells", true);
      t.finish();
      s.tags.push_back(std::move(tag));
    }
  }
  if (const Json* pts = r.rawOptional("points")) {
    if (!pts->is_array()) r.fail("points", "expected an array of {\"position\", \"rcs\"} objects");
    for (size_t i = 0; i < pts->size(); ++i) {
      ObjectReader p((*pts)[i], file, jsonPointerChild(r.pointer("points"), i));
      PointClutter c;
      c.position = readVec3(p, "position", Quantity::Length);
      c.rcs_m2 = p.quantity("rcs", Quantity::Rcs, Bounds::closed(1e-10, 1e6));
      p.finish();
      s.points.push_back(c);
    }
  }
  if (const Json* pls = r.rawOptional("plates")) {
    if (!pls->is_array()) r.fail("plates", "expected an array of plate objects");
    for (size_t i = 0; i < pls->size(); ++i) {
      ObjectReader p((*pls)[i], file, jsonPointerChild(r.pointer("plates"), i));
      PlateClutter c;
      c.centre = readVec3(p, "centre", Quantity::Length);
      c.normal = readUnit(p, "normal");
      c.u = readUnit(p, "u");
      if (std::abs(c.u.dot(c.normal)) > 1e-6) p.fail("u", "must be perpendicular to \"normal\"");
      c.width = p.quantity("width", Quantity::Length, Bounds{0.0, 50.0, true, false});
      c.height = p.quantity("height", Quantity::Length, Bounds{0.0, 50.0, true, false});
      c.cell = p.quantity("cell", Quantity::Length, 0.1, Bounds::closed(5e-3, 1.0));
      p.finish();
      s.plates.push_back(c);
    }
  }
  if (auto g = r.objectOptional("ground")) {
    GroundClutter gc;
    gc.surface = g->string("surface", "custom");
    if (!g->has("gamma")) {
      try {
        gc.gamma = groundGamma(gc.surface);
      } catch (const std::invalid_argument& e) {
        g->fail("surface", e.what());
      }
    }
    if (g->has("gamma")) gc.gamma = fromDb(g->quantity("gamma", Quantity::Dimensionless, Bounds::closed(-80.0, 0.0)));
    gc.extent = g->quantity("extent", Quantity::Length, 4.0, Bounds{0.0, 40.0, true, false});
    gc.cell = g->quantity("cell", Quantity::Length, 0.05, Bounds::closed(5e-3, 1.0));
    gc.seed = static_cast<uint64_t>(g->integer("seed", 7, Bounds::closed(0, 1e15)));
    if (std::pow(gc.extent / gc.cell, 2) > 200000.0) g->fail("cell", "too many ground cells (extent/cell)^2 > 200000");
    g->finish();
    s.ground = gc;
  }
  r.finish();
  return s;
}

Scene loadScene(const std::string& path) { return parseScene(loadJsonFile(path), path); }

Vec3 sceneLookAt(const Scene& s) {
  if (s.look_at) return *s.look_at;
  if (s.tags.empty()) return Vec3::Zero();
  const auto box = geometry::crArrayFootprint(s.tags[0].cr);
  Vec3 c = box.center();
  c.z() = 0.0;
  return s.tags[0].worldFromTag * c;
}

RadarPose radarPoseAt(double r, double theta, double phi, const Vec3& look_at, double offset_e, double offset_h) {
  RadarPose p;
  p.position = r * Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  Vec3 b = (look_at - p.position).normalized();
  Vec3 h = Vec3::UnitZ().cross(b);
  if (h.norm() < 1e-9) h = Vec3::UnitY().cross(b);  // looking straight down or up
  h.normalize();
  Vec3 e = b.cross(h);
  // Offsets: elevation about h, then azimuth about e.
  const Eigen::Matrix3d rot = (Eigen::AngleAxisd(offset_h, e) * Eigen::AngleAxisd(-offset_e, h)).toRotationMatrix();
  b = rot * b;
  h = rot * h;
  e = rot * e;
  p.worldFromRadar.col(0) = h;
  p.worldFromRadar.col(1) = e;
  p.worldFromRadar.col(2) = b;
  return p;
}

double patternGainToward(const RadarParams& radar, const RadarPose& pose, const Vec3& target, const Vec3& from) {
  const Vec3 u = (target - from).normalized();
  return antennaModel(radar).gain(u.dot(pose.h()), u.dot(pose.e()), u.dot(pose.b()));
}

void azimuthElevation(const RadarPose& pose, const Vec3& point, double* az, double* el) {
  const Vec3 u = (point - pose.position).normalized();
  const double uh = u.dot(pose.h()), ue = u.dot(pose.e()), ub = u.dot(pose.b());
  *az = std::atan2(uh, ub);
  *el = std::asin(std::clamp(ue, -1.0, 1.0));
}

cd platePoAmplitude(const Vec3& c, const Vec3& n, const Vec3& u, double w, double h, const Vec3& radar,
                    double freq_hz) {
  const Vec3 rhat = (radar - c).normalized();
  const double cosi = n.dot(rhat);
  if (cosi <= 0.0) return 0.0;
  const Vec3 v = n.cross(u);
  const double lambda = kC / freq_hz, k = 2 * M_PI / lambda;
  const double amp = 2.0 * std::sqrt(M_PI) / lambda * w * h * cosi * sincx(k * w * u.dot(rhat)) * sincx(k * h * v.dot(rhat));
  return cd(0.0, -amp);
}

std::vector<Scatterer> sceneScatterers(const Scene& scene, const RadarPose& pose, double freq_hz,
                                       const hardware::Impairments* imp) {
  std::vector<Scatterer> out;
  const hardware::TagBlock* asBuilt = imp && imp->tag.enabled ? &imp->tag : nullptr;
  std::optional<hardware::Surface> bounce;
  if (imp && imp->ground.enabled && imp->ground.multipath && scene.ground) {
    try {
      bounce = hardware::surface(scene.ground->surface);
    } catch (const std::invalid_argument&) {
      // "custom" gamma: no permittivity, no specular bounce.
    }
  }
  const double zg = imp ? -imp->ground.height : 0.0;
  auto mirror = [&](const Vec3& v) { return Vec3(v.x(), v.y(), 2.0 * zg - v.z()); };
  const double roughAmp = asBuilt ? hardware::roughnessAmplitudeFactor(asBuilt->roughness_rms, kC / freq_hz) /
                                        std::sqrt(asBuilt->rcs_loss)
                                  : 1.0;
  const Vec3 polWorld = scene.pol == em::Pol::VV ? pose.e() : pose.h();
  for (size_t ti = 0; ti < scene.tags.size(); ++ti) {
    const SceneTag& t = scene.tags[ti];
    TF_CHECK(t.model != nullptr);
    const Eigen::Matrix3d tagFromWorld = t.worldFromTag.linear().transpose();
    const auto box = geometry::crArrayFootprint(t.cr);
    const double width = box.sizes().y();
    std::unique_ptr<hardware::TagOcclusion> occ;
    if (asBuilt && asBuilt->occlusion) occ = std::make_unique<hardware::TagOcclusion>(t.cr);
    // As built: each CR is one of `variants` perturbed CRs (face-angle errors), solved by SBR;
    // its amplitude is the nominal model's times the variant's SBR ratio at the same look.
    std::vector<std::shared_ptr<CrAmplitudeModel>> variants, nominal;
    if (asBuilt && asBuilt->face_angle_rms > 0.0) {
      std::mt19937_64 rng(mixSeed(asBuilt->seed, ti));
      nominal.push_back(sbrCrModel(t.cr, kFabRaysPerLambda));
      for (int v = 0; v < asBuilt->variants; ++v)
        variants.push_back(sbrCrModelFromMesh(hardware::perturbedMountedCr(t.cr, asBuilt->face_angle_rms, rng), kFabRaysPerLambda));
    }
    const Vec3 radarInTag = t.worldFromTag.inverse() * pose.position;
    for (int bit = 0; bit < static_cast<int>(t.cr.bits.size()); ++bit) {
      if (t.cr.bits[size_t(bit)] == '1') {
        for (int row = 0; row < t.cr.n_y; ++row) {
          const Vec3 corner = t.worldFromTag * geometry::tagFromCr(t.cr, bit, row).translation();
          const em::Direction look = lookInTag(t.worldFromTag, corner, pose.position);
          const em::Amplitudes a = t.model->amplitude(look, freq_hz);
          cd s = projectPol(a, look, tagFromWorld, polWorld);
          if (!variants.empty()) {
            const size_t v = size_t(mixSeed(asBuilt->seed, ti, uint64_t(bit), uint64_t(row)) % variants.size());
            const cd sn = projectPol(nominal[0]->amplitude(look, freq_hz), look, tagFromWorld, polWorld);
            const cd sv = projectPol(variants[v]->amplitude(look, freq_hz), look, tagFromWorld, polWorld);
            if (std::abs(sn) > 0.0) s *= std::abs(sv) / std::abs(sn);
          }
          if (asBuilt) s *= roughAmp * (occ ? occ->factor(bit, row, radarInTag) : 1.0);
          out.push_back({corner, s, int(ti), bit, row});
          if (bounce && corner.z() > zg && pose.position.z() > zg) {
            // Double bounce: the CR seen from the image radar, placed at its own image.
            const Vec3 image = mirror(pose.position);
            const em::Direction lookI = lookInTag(t.worldFromTag, corner, image);
            const em::Amplitudes aI = t.model->amplitude(lookI, freq_hz);
            cd sI = projectPol(aI, lookI, tagFromWorld, mirror(polWorld));
            if (asBuilt) sI *= roughAmp * (occ ? occ->factor(bit, row, t.worldFromTag.inverse() * image) : 1.0);
            const double sinPsi = ((corner.z() - zg) + (pose.position.z() - zg)) / (image - corner).norm();
            const cd g = hardware::specularReflection(*bounce, std::asin(std::clamp(sinPsi, 0.0, 1.0)),
                                                      scene.pol == em::Pol::VV, freq_hz);
            if (sI != cd(0.0)) out.push_back({mirror(corner), g * g * sI, int(ti), bit, -2});
          }
        }
      } else if (t.flat_zero_cells) {
        const Vec3 c = t.worldFromTag * Vec3(-bit * t.cr.d_x, box.center().y(), 0.0);
        const cd s = platePoAmplitude(c, t.worldFromTag.linear() * Vec3::UnitZ(), t.worldFromTag.linear() * Vec3::UnitX(),
                                      t.cr.d_x, width, pose.position, freq_hz);
        out.push_back({c, s, int(ti), bit, -1});
      }
    }
  }
  for (const auto& p : scene.points) out.push_back({p.position, cd(std::sqrt(p.rcs_m2), 0.0), -1, -1, -1});
  for (const auto& pl : scene.plates) {
    const Vec3 v = pl.normal.cross(pl.u);
    const int nu = std::max(1, int(std::ceil(pl.width / pl.cell))), nv = std::max(1, int(std::ceil(pl.height / pl.cell)));
    const double cw = pl.width / nu, ch = pl.height / nv;
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) {
        const Vec3 c = pl.centre + ((i + 0.5) * cw - 0.5 * pl.width) * pl.u + ((j + 0.5) * ch - 0.5 * pl.height) * v;
        out.push_back({c, platePoAmplitude(c, pl.normal, pl.u, cw, ch, pose.position, freq_hz), -1, -1, -1});
      }
  }
  if (scene.ground) {
    const GroundClutter& g = *scene.ground;
    const Vec3 centre = sceneLookAt(scene);
    const int n = std::max(1, int(std::round(g.extent / g.cell)));
    const double cell = g.extent / n;
    std::mt19937_64 rng(g.seed);
    std::normal_distribution<double> gauss(0.0, std::sqrt(0.5));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const Vec3 c(centre.x() + (i + 0.5) * cell - 0.5 * g.extent, centre.y() + (j + 0.5) * cell - 0.5 * g.extent, 0.0);
        const double gr = gauss(rng), gi = gauss(rng);  // drawn for every cell: the speckle does not depend on the pose
        bool underTag = false;
        for (const auto& t : scene.tags) {
          const auto box = geometry::crArrayFootprint(t.cr);
          const Vec3 local = t.worldFromTag.inverse() * c;
          if (local.x() >= box.min().x() && local.x() <= box.max().x() && local.y() >= box.min().y() &&
              local.y() <= box.max().y() && std::abs(local.z()) < 0.05)
            underTag = true;
        }
        if (underTag) continue;
        const double cosi = std::max(0.0, (pose.position - c).normalized().z());
        const double sigma = g.gamma * cosi * cell * cell;
        out.push_back({c, std::sqrt(sigma) * cd(gr, gi), -1, -1, -1});
      }
  }
  return out;
}

}  // namespace tagforge::readout
