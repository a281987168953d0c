// The fit: weighted least squares over the observations with Ceres (Levenberg-Marquardt), the
// Jacobian by finite differences of the forward model, the covariance from ceres::Covariance.
//
//   minimise chi^2(x) = sum_i ((y_i(x) - m_i) / sigma_i)^2,  x within [LO, HI] per parameter
//   J_ij = (r_i(x + h_j e_j) - r_i(x - h_j e_j)) / (2 h_j)   (one-sided at a bound)
//   C = (J^T J)^-1 at the solution (ceres::Covariance, DENSE_SVD), times chi^2 / (n - p) when some
//   sigma is unknown (unit weight), else as is; the parameter's uncertainty is sqrt(C_jj).
// A rank-deficient J (two parameters the measurements cannot tell apart, e.g. losses and noise
// figure from SNR alone, which enter only as their sum in dB) is reported: identifiable = false,
// the uncertainties NaN, and the null direction (the combination not determined) from the SVD of J.
// Ceres runs single-threaded: the result is the same for any OMP_NUM_THREADS (the forward models
// are deterministic for any thread count themselves).
#include <ceres/ceres.h>

#include <Eigen/SVD>
#include <atomic>
#include <cmath>
#include <limits>

#include "core/log.h"
#include "readout/calibrate/calibrate.h"

namespace tagforge::readout::calibrate {

namespace {

struct Shared {
  const ForwardModel& model;
  const Json& profile;
  const std::vector<FitParameter>& params;
  std::atomic<int> evaluations{0};
};

class MeasurementCost : public ceres::CostFunction {
 public:
  MeasurementCost(Shared& s, const Measurement& m) : s_(s), m_(m) {
    set_num_residuals(static_cast<int>(m.obs.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(s.params.size()));
  }

  bool residualsAt(const std::vector<double>& x, std::vector<double>& r) const {
    try {
      ++s_.evaluations;
      const auto pred = s_.model.predict(applyParameters(s_.profile, s_.params, x), m_);
      r.resize(pred.size());
      for (size_t i = 0; i < pred.size(); ++i) {
        r[i] = (pred[i] - m_.obs[i].value) / m_.obs[i].sigma;
        if (!std::isfinite(r[i])) return false;
      }
      return true;
    } catch (const InputError&) {
      return false;  // the trial profile does not parse: an infeasible step
    }
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const size_t p = s_.params.size(), n = m_.obs.size();
    std::vector<double> x(parameters[0], parameters[0] + p), r;
    if (!residualsAt(x, r)) return false;
    for (size_t i = 0; i < n; ++i) residuals[i] = r[i];
    if (jacobians && jacobians[0]) {
      for (size_t j = 0; j < p; ++j) {
        const FitParameter& fp = s_.params[j];
        std::vector<double> xp = x, xm = x, rp, rm;
        xp[j] = std::min(x[j] + fp.step, fp.hi);
        xm[j] = std::max(x[j] - fp.step, fp.lo);
        bool okP = residualsAt(xp, rp), okM = residualsAt(xm, rm);
        if (!okP) { xp = x; rp = r; okP = true; }
        if (!okM) { xm = x; rm = r; okM = true; }
        const double dx = xp[j] - xm[j];
        for (size_t i = 0; i < n; ++i) jacobians[0][i * p + j] = dx > 0 ? (rp[i] - rm[i]) / dx : 0.0;
      }
    }
    return true;
  }

 private:
  Shared& s_;
  const Measurement& m_;
};

}  // namespace

std::unique_ptr<ForwardModel> makeModel(const Dataset& d, const Json& base_profile) {
  if (d.engine == Engine::Fsk) return makeFskModel(d);
  return makeSlantModel(d, parseSlantProfile(base_profile));
}

FitResult fit(const Dataset& d, const ForwardModel& model, const Json& profile, const std::vector<FitParameter>& params,
              const FitOptions& opt) {
  const size_t p = params.size();
  Shared shared{model, profile, params};
  std::vector<double> x(p);
  for (size_t j = 0; j < p; ++j) x[j] = params[j].initial;
  // The start must parse (a bad --fit value or unit is the user's, exit 2).
  {
    const Json start = applyParameters(profile, params, x);
    try {
      for (const auto& m : d.rows) (void)model.predict(start, m);
    } catch (const InputError& e) {
      throw InputError("--fit", "", std::string("the start values do not give a valid radar profile: ") + e.what());
    }
  }
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const auto& m : d.rows) problem.AddResidualBlock(new MeasurementCost(shared, m), nullptr, x.data());
  for (size_t j = 0; j < p; ++j) {
    if (params[j].lo > -1e299) problem.SetParameterLowerBound(x.data(), int(j), params[j].lo);
    if (params[j].hi < 1e299) problem.SetParameterUpperBound(x.data(), int(j), params[j].hi);
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = 1;
  so.max_num_iterations = opt.max_iterations;
  so.function_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-9;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  FitResult res;
  res.iterations = static_cast<int>(summary.iterations.size());
  res.converged = summary.termination_type == ceres::CONVERGENCE;
  res.termination = summary.message;
  res.profile = applyParameters(profile, params, x);

  // Residuals at the solution.
  bool anyUnknown = false;
  size_t n = 0;
  for (const auto& m : d.rows) {
    const auto pred = model.predict(res.profile, m);
    ++shared.evaluations;
    for (size_t i = 0; i < m.obs.size(); ++i) {
      const Observation& o = m.obs[i];
      ResidualRow row;
      row.where = o.where;
      row.kind = observableName(o.kind);
      row.pose = m.pose;
      row.measured = o.value;
      row.predicted = pred[i];
      row.sigma = o.sigma;
      row.normalized = (pred[i] - o.value) / o.sigma;
      res.chi2 += row.normalized * row.normalized;
      res.residuals.push_back(row);
      anyUnknown = anyUnknown || !o.sigma_known;
      ++n;
    }
  }
  res.dof = static_cast<int>(n) - static_cast<int>(p);
  res.reduced_chi2 = res.dof > 0 ? res.chi2 / res.dof : std::numeric_limits<double>::quiet_NaN();
  res.covariance_scaled = anyUnknown;

  // The Jacobian at the solution (for the rank and the null direction).
  ceres::CRSMatrix crs;
  double cost = 0.0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int rr = 0; rr < crs.num_rows; ++rr)
    for (int k = crs.rows[size_t(rr)]; k < crs.rows[size_t(rr) + 1]; ++k) J(rr, crs.cols[size_t(k)]) = crs.values[size_t(k)];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  const double smax = sv.size() ? sv(0) : 0.0, smin = sv.size() ? sv(sv.size() - 1) : 0.0;
  const double kRcond = 1e-7;
  res.identifiable = sv.size() == Eigen::Index(p) && smax > 0 && smin > kRcond * smax;

  const double nan = std::numeric_limits<double>::quiet_NaN();
  res.covariance.assign(p, std::vector<double>(p, nan));
  res.correlation.assign(p, std::vector<double>(p, nan));
  bool covOk = false;
  if (res.identifiable) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.min_reciprocal_condition_number = kRcond * kRcond;
    co.num_threads = 1;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
    if (cov.Compute(blocks, &problem)) {
      std::vector<double> c(p * p);
      cov.GetCovarianceBlock(x.data(), x.data(), c.data());
      const double scale = anyUnknown ? res.reduced_chi2 : 1.0;
      covOk = std::isfinite(scale);
      for (size_t a = 0; a < p; ++a)
        for (size_t b = 0; b < p; ++b) res.covariance[a][b] = c[a * p + b] * scale;
    } else {
      res.identifiable = false;
    }
  }
  if (!res.identifiable) {
    const Eigen::VectorXd v = svd.matrixV().col(Eigen::Index(p) - 1);
    res.null_direction.assign(v.data(), v.data() + v.size());
    // A sign convention: the largest component positive.
    Eigen::Index imax = 0;
    v.cwiseAbs().maxCoeff(&imax);
    if (v(imax) < 0)
      for (double& c : res.null_direction) c = -c;
  }
  for (size_t j = 0; j < p; ++j) {
    ParameterResult pr;
    pr.pointer = params[j].pointer;
    pr.unit = params[j].unit;
    pr.initial = params[j].initial;
    pr.value = x[j];
    pr.sigma = covOk ? std::sqrt(res.covariance[j][j]) : nan;
    pr.at_bound = (params[j].lo > -1e299 && x[j] <= params[j].lo + 1e-9 * std::max(1.0, std::abs(params[j].lo))) ||
                  (params[j].hi < 1e299 && x[j] >= params[j].hi - 1e-9 * std::max(1.0, std::abs(params[j].hi)));
    res.params.push_back(pr);
  }
  if (covOk)
    for (size_t a = 0; a < p; ++a)
      for (size_t b = 0; b < p; ++b)
        res.correlation[a][b] = res.covariance[a][b] / std::sqrt(res.covariance[a][a] * res.covariance[b][b]);
  res.evaluations = shared.evaluations.load();
  return res;
}

Json fitResultJson(const FitResult& r) {
  auto num = [](double v) -> Json { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  auto mat = [&](const std::vector<std::vector<double>>& m) {
    Json a = Json::array();
    for (const auto& row : m) {
      Json jr = Json::array();
      for (double v : row) jr.push_back(num(v));
      a.push_back(jr);
    }
    return a;
  };
  Json params = Json::array();
  for (const auto& p : r.params)
    params.push_back({{"pointer", p.pointer}, {"unit", p.unit}, {"initial", p.initial}, {"value", p.value},
                      {"sigma", num(p.sigma)}, {"at_bound", p.at_bound}, {"json", parameterValueJson(p.value, p.unit)}});
  Json res = Json::array();
  for (const auto& q : r.residuals)
    res.push_back({{"where", q.where}, {"kind", q.kind},
                   {"pose", {{"range_m", q.pose.r_m}, {"theta_deg", radToDeg(q.pose.theta)}, {"phi_deg", radToDeg(q.pose.phi)}}},
                   {"measured", q.measured}, {"predicted", num(q.predicted)}, {"sigma", q.sigma}, {"normalized", num(q.normalized)}});
  Json j = {{"parameters", params},
            {"covariance", mat(r.covariance)},
            {"correlation", mat(r.correlation)},
            {"identifiable", r.identifiable},
            {"chi2", r.chi2},
            {"dof", r.dof},
            {"reduced_chi2", num(r.reduced_chi2)},
            {"covariance_scaled", r.covariance_scaled},
            {"iterations", r.iterations},
            {"evaluations", r.evaluations},
            {"converged", r.converged},
            {"termination", r.termination},
            {"residuals", res}};
  if (!r.null_direction.empty()) j["null_direction"] = r.null_direction;
  return j;
}

}  // namespace tagforge::readout::calibrate
