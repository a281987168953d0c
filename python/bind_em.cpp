// tagforge.rcs (the `tagforge rcs` sweep: SBR, PO or Van Atta; numpy samples and, with output=,
// the same CSV + sidecar the CLI writes), tagforge.RcsMap, tagforge.read_rcs_map.
//
// | argument        | unit | default          | valid range                          |
// |-----------------|------|------------------|--------------------------------------|
// | freq_hz         | Hz   | required         | > 0; numbers, or a CLI string "79GHz", "76GHz:81GHz:1GHz" |
// | theta_deg       | deg  | required         | [0, 180]; numbers or "0:90:1"        |
// | phi_deg         | deg  | 0                | numbers or "-30:30:5"                |
// | pols            | -    | "VV,HH,VH,HV"    | list or comma string of VV HH VH HV  |
// | method          | -    | "auto"           | auto (vaa for a vaa_tag / vaa_linear_tag spec, else sbr), sbr, po, vaa |
// | rays_per_lambda | -    | 10               | [1, 100]                             |
// | max_bounces     | -    | 10               | [1, 50]                              |
// | bistatic_deg    | deg  | None             | (theta_s, phi_s) of the receiver     |
// | modulator_state | -    | 0                | 0, 1 or "modulated" ((s0 - s1)/2) (vaa) |
// | structural      | -    | True             | vaa: add the metal's SBR solution    |
// | units           | -    | "m"              | length unit of a mesh file (3MF: mm) |
// | threads         | -    | 0 (all)          | >= 0; results do not depend on it    |
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "core/error.h"
#include "core/output_path.h"
#include "em/rcs_map.h"
#include "em/rcs_solver.h"
#include "em/sweep.h"
#include "python/convert.h"
#include "python/mesh_arg.h"
#include "tagforge/version.h"

namespace tagforge::py {

using namespace tagforge::em;

namespace {

std::vector<Pol> polList(const pyb::handle& obj) {
  std::vector<std::string> names;
  if (pyb::isinstance<pyb::str>(obj)) {
    const std::string s = obj.cast<std::string>();
    size_t start = 0;
    for (size_t i = 0; i <= s.size(); ++i)
      if (i == s.size() || s[i] == ',') {
        names.push_back(s.substr(start, i - start));
        start = i + 1;
      }
  } else {
    names = obj.cast<std::vector<std::string>>();
  }
  std::vector<Pol> pols;
  for (const auto& n : names) {
    try {
      pols.push_back(parsePol(n));
    } catch (const std::invalid_argument& e) {
      throw InputError("pols", "", e.what());
    }
  }
  if (pols.empty()) throw InputError("pols", "", "needs at least one polarization");
  return pols;
}

pyb::array_t<std::complex<double>> samples(const RcsMap& map) {
  const RcsMapMeta& m = map.meta;
  pyb::array_t<std::complex<double>> a({pyb::ssize_t(m.frequencies_hz.size()), pyb::ssize_t(m.theta_deg.size()),
                                        pyb::ssize_t(m.phi_deg.size()), pyb::ssize_t(m.pols.size())});
  TF_CHECK_EQ(size_t(a.size()), map.s.size());
  // RcsMap stores frequency x theta x phi x pol, pol fastest: the C order of this array.
  std::copy(map.s.begin(), map.s.end(), a.mutable_data());
  return a;
}

pyb::array_t<double> rcsArray(const RcsMap& map, bool db) {
  auto s = samples(map);
  pyb::array_t<double> a(std::vector<pyb::ssize_t>(s.shape(), s.shape() + s.ndim()));
  double* out = a.mutable_data();
  for (size_t i = 0; i < map.s.size(); ++i) {
    const double sig = std::norm(map.s[i]);
    // Same floor as the CSV's rcs_dbsm column.
    out[i] = db ? (sig > 0 ? std::max(10 * std::log10(sig), -300.0) : -300.0) : sig;
  }
  return a;
}

pyb::dict metaDict(const RcsMap& map) {
  const RcsMapMeta& m = map.meta;
  pyb::dict d;
  d["tool_version"] = m.tool_version;
  d["input"] = m.input;
  d["input_sha256"] = m.input_sha256;
  d["method"] = m.method;
  d["rays_per_lambda"] = m.rays_per_lambda;
  d["max_bounces"] = m.max_bounces;
  d["frequencies_hz"] = m.frequencies_hz;
  d["theta_deg"] = m.theta_deg;
  d["phi_deg"] = m.phi_deg;
  if (map.bistatic()) {
    d["theta_s_deg"] = *m.theta_s_deg;
    d["phi_s_deg"] = *m.phi_s_deg;
  }
  std::vector<std::string> pols;
  for (Pol p : m.pols) pols.push_back(polName(p));
  d["polarizations"] = pols;
  d["wall_time_s"] = m.wall_time_s;
  d["extra"] = fromJson(m.extra);
  return d;
}

RcsMap runRcs(const pyb::object& input, const pyb::object& freqObj, const pyb::object& thetaObj,
              const pyb::object& phiObj, const pyb::object& polsObj, std::string method, double raysPerLambda,
              int maxBounces, const pyb::object& bistatic, const pyb::object& modulatorStateObj, bool structuralOn,
              const pyb::object& unitsObj, int threads, const pyb::object& output) {
  constexpr double deg = kPi / 180.0;
  SweepSpec spec;
  spec.freqs_hz = valueList(freqObj, Quantity::Frequency, 1.0, "freq_hz");
  for (double f : spec.freqs_hz)
    if (!(f > 0)) throw InputError("freq_hz", "", "frequencies must be > 0");
  spec.theta = valueList(thetaObj, Quantity::Angle, deg, "theta_deg");
  spec.phi = valueList(phiObj, Quantity::Angle, deg, "phi_deg");
  // Axes in any order, as the CLI takes them (em::orderAxis: the map is in ascending order then).
  spec.freqs_hz = orderAxis(std::move(spec.freqs_hz)).values;
  spec.theta = orderAxis(std::move(spec.theta)).values;
  spec.phi = orderAxis(std::move(spec.phi)).values;
  for (double t : spec.theta)
    if (t < 0 || t > kPi + 1e-12) throw InputError("theta_deg", "", "theta must lie in [0, 180] deg");
  spec.pols = polList(polsObj);
  if (!(raysPerLambda >= 1 && raysPerLambda <= 100)) throw InputError("rays_per_lambda", "", "must lie in [1, 100]");
  if (maxBounces < 1 || maxBounces > 50) throw InputError("max_bounces", "", "must lie in [1, 50]");
  // 0, 1 or "modulated" (also "0" / "1"): em/rcs_solver.h checks the value.
  std::string modulatorState;
  if (pyb::isinstance<pyb::str>(modulatorStateObj)) {
    modulatorState = modulatorStateObj.cast<std::string>();
  } else if (PyIndex_Check(modulatorStateObj.ptr()) && !pyb::isinstance<pyb::bool_>(modulatorStateObj)) {
    // Python and numpy integers (anything with __index__), not bools.
    modulatorState = std::to_string(pyb::int_(modulatorStateObj).cast<long long>());
  } else {
    throw InputError("modulator_state", "", "expected 0, 1 or \"modulated\"");
  }
  if (threads < 0) throw InputError("threads", "", "must be >= 0 (0: all OpenMP threads)");
  spec.threads = threads;
  if (!bistatic.is_none()) {
    const auto tp = valueList(bistatic, Quantity::Angle, deg, "bistatic_deg");
    if (tp.size() != 2) throw InputError("bistatic_deg", "", "expected (theta_s_deg, phi_s_deg)");
    spec.observer = Direction{tp[0], tp[1]};
  }
  std::string outPath;
  if (!output.is_none()) {
    outPath = pathString(output);
    if (outPath.size() < 5 || outPath.substr(outPath.size() - 4) != ".csv")
      throw InputError(outPath, "", "the map must be written to a .csv file");
  }
  const GeometryInput in = geometryInput(input, unitsObj.is_none() ? "m" : unitsObj.cast<std::string>(), !unitsObj.is_none());
  if (!outPath.empty()) {
    checkOutputFile(outPath, "map", {in.input});
    checkOutputFile(sidecarPath(outPath), "map sidecar", {in.input});
  }
  if (in.surface.empty()) throw InputError(in.input, "", "the geometry has no faces");
  const double fmax = *std::max_element(spec.freqs_hz.begin(), spec.freqs_hz.end());

  SweepResult r;
  RcsSolverSet solvers;
  {
    // The sweep runs on OpenMP threads that never touch Python.
    pyb::gil_scoped_release release;
    // As `tagforge rcs` (cli/cmd_rcs.cpp): the same factory.
    RcsSolverRequest rq;
    rq.method = method;
    rq.max_freq_hz = fmax;
    rq.rays_per_lambda = raysPerLambda;
    rq.max_bounces = maxBounces;
    rq.modulator_state = modulatorState;
    rq.modulator_state_given = modulatorState != "0";
    rq.structural = structuralOn;
    solvers = makeRcsSolver(in.surface, in.spec ? &*in.spec : nullptr, rq, in.input, "modulator_state");
    r = runSweep(*solvers.solver, spec);
  }
  // The sidecar facts exactly as `tagforge rcs` records them.
  RcsMapMeta& m = r.map.meta;
  m.tool_version = kVersion;
  m.input = in.input;
  m.input_sha256 = in.input_sha256;
  m.input_units = in.input_units;
  const bool rays = solvers.rays;
  m.rays_per_lambda = rays ? raysPerLambda : 0.0;
  m.max_bounces = rays ? maxBounces : 1;
  m.extra.update(solvers.sidecarExtra());
  m.extra.update(Json{{"rays", r.stats.rays}, {"ray_bounces", r.stats.ray_bounces}, {"occlusion_rays", r.stats.occlusion_rays},
                      {"triangles", in.surface.numTriangles()}, {"directions", r.directions}});
  if (!outPath.empty()) writeRcsMap(r.map, outPath);
  return std::move(r.map);
}

}  // namespace

void bindEm(pyb::module_& m) {
  pyb::class_<RcsMap>(m, "RcsMap",
                      "An RCS map: complex amplitudes s over frequency x theta x phi x polarization (sigma = |s|^2)")
      .def_property_readonly("s", &samples, "complex128 array (n_freq, n_theta, n_phi, n_pol), sqrt(m^2)")
      .def_property_readonly("rcs_m2", [](const RcsMap& r) { return rcsArray(r, false); }, "sigma = |s|^2 (m^2), same shape as s")
      .def_property_readonly("rcs_dbsm", [](const RcsMap& r) { return rcsArray(r, true); }, "10 log10(sigma) (dBsm, floor -300)")
      .def_property_readonly("freqs_hz", [](const RcsMap& r) { return pyb::array_t<double>(pyb::cast(r.meta.frequencies_hz)); })
      .def_property_readonly("theta_deg", [](const RcsMap& r) { return pyb::array_t<double>(pyb::cast(r.meta.theta_deg)); })
      .def_property_readonly("phi_deg", [](const RcsMap& r) { return pyb::array_t<double>(pyb::cast(r.meta.phi_deg)); })
      .def_property_readonly("pols", [](const RcsMap& r) {
        std::vector<std::string> p;
        for (Pol q : r.meta.pols) p.push_back(polName(q));
        return p;
      })
      .def_property_readonly("bistatic", &RcsMap::bistatic)
      .def_property_readonly("method", [](const RcsMap& r) { return r.meta.method; })
      .def_property_readonly("meta", &metaDict, "the sidecar's facts (input, SHA-256, method, grids, wall time, extra)")
      .def(
          "write", [](const RcsMap& r, const pyb::object& path) { writeRcsMap(r, pathString(path)); }, pyb::arg("path"),
          "Writes NAME.csv and the sidecar NAME.json atomically (CONVENTIONS.md format)")
      .def(
          "interpolate_rcs",
          [](const RcsMap& r, double f, double theta_deg, double phi_deg, const std::string& pol) {
            Pol p;
            try {
              p = parsePol(pol);
            } catch (const std::invalid_argument& e) {
              throw InputError("pol", "", e.what());
            }
            return r.interpolateRcs(f, theta_deg * kPi / 180, phi_deg * kPi / 180, p);
          },
          pyb::arg("freq_hz"), pyb::arg("theta_deg"), pyb::arg("phi_deg"), pyb::arg("pol") = "VV",
          "Trilinear interpolation of sigma in dB inside the grid, returned in m^2")
      .def("__repr__", [](const RcsMap& r) {
        return "<tagforge.RcsMap " + r.meta.method + " " + std::to_string(r.meta.frequencies_hz.size()) + " freq x " +
               std::to_string(r.meta.theta_deg.size()) + " theta x " + std::to_string(r.meta.phi_deg.size()) + " phi x " +
               std::to_string(r.meta.pols.size()) + " pol>";
      });

  m.def("rcs", &runRcs, pyb::arg("input"), pyb::arg("freq_hz"), pyb::arg("theta_deg"), pyb::arg("phi_deg") = 0.0,
        pyb::arg("pols") = "VV,HH,VH,HV", pyb::arg("method") = "auto", pyb::arg("rays_per_lambda") = 10.0,
        pyb::arg("max_bounces") = 10, pyb::arg("bistatic_deg") = pyb::none(), pyb::arg("modulator_state") = 0,
        pyb::arg("structural") = true, pyb::arg("units") = pyb::none(), pyb::arg("threads") = 0,
        pyb::arg("output") = pyb::none(),
        "RCS map of a Mesh, a spec (path, dict or JSON string) or a mesh file, like `tagforge rcs`; with output=NAME.csv "
        "also writes the CSV + sidecar the CLI writes");
  m.def(
      "read_rcs_map", [](const pyb::object& path) { return readRcsMap(pathString(path)); }, pyb::arg("path"),
      "Reads and checks a map written by `tagforge rcs` or tagforge.rcs (CSV + sidecar)");
}

}  // namespace tagforge::py
