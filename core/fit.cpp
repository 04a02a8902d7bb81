#include "core/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/chi_square.hpp"
#include "core/fit_nlopt.hpp"
#include "core/identifiability.hpp"

namespace gyrocal {

const char* to_string(FitMethod method) {
  return method == FitMethod::kLinear ? "linear" : "nlopt";
}
const char* to_string(FitLoss loss) {
  return loss == FitLoss::kL2 ? "l2" : "huber";
}

bool FitOptions::is_valid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (loss == FitLoss::kHuber && method != FitMethod::kNlopt)
    return fail("the Huber loss needs the nlopt method");
  if (!(huber_delta > 0)) return fail("huber_delta must be > 0");
  if (!(placement_std_deg >= 0)) return fail("placement_std_deg must be >= 0");
  if (!(shared_rate_rel_std >= 0)) return fail("shared_rate_rel_std must be >= 0");
  if (!(sem_floor_dps > 0)) return fail("sem_floor_dps must be > 0");
  if (!(suspect_sigma > 0)) return fail("suspect_sigma must be > 0");
  if (max_evaluations < 1) return fail("max_evaluations must be >= 1");
  return true;
}

bool FitReport::trustworthy(double p_value_min) const {
  return suspect_steps.empty() && (!p_value || *p_value >= p_value_min) &&
         termination != FitTermination::kFailure;
}

std::string FitReport::brief_report() const {
  std::ostringstream s;
  s << "fit (" << to_string(method) << ", " << to_string(loss) << "): chi2 " << chi2 << " on "
    << dof << " dof";
  if (p_value) s << ", p " << *p_value;
  s << ", residual rms " << rms_dps << " dps";
  if (loo_rms_dps) s << ", leave-one-out rms " << *loo_rms_dps << " dps";
  if (validation_rms_dps) s << ", validation rms " << *validation_rms_dps << " dps";
  if (!suspect_steps.empty()) {
    s << ", suspect steps:";
    for (const auto& id : suspect_steps) s << ' ' << id;
  }
  return s.str();
}

Eigen::Matrix<double, 3, kParamCount> prediction_jacobian(const CalibrationParams& p,
                                                          const Eigen::Vector3d& w) {
  const Eigen::Matrix3d t_inv = misalignment_matrix(p.alpha_rad).inverse();
  const Eigen::Vector3d v = t_inv * w;
  const Eigen::Matrix3d k_t_inv = p.gain.asDiagonal() * t_inv;
  Eigen::Matrix<double, 3, kParamCount> j = Eigen::Matrix<double, 3, kParamCount>::Zero();
  for (int r = 0; r < 3; ++r) j(r, r) = v[r];
  // ∂T/∂α for α = (yz, zy, xz, zx, xy, yx): one entry of ±1 each, as placed in T.
  constexpr int kRow[6] = {0, 0, 1, 1, 2, 2}, kCol[6] = {1, 2, 0, 2, 0, 1};
  constexpr double kSign[6] = {-1, 1, 1, -1, -1, 1};
  for (int a = 0; a < 6; ++a) {
    Eigen::Vector3d e_v = Eigen::Vector3d::Zero();
    e_v[kRow[a]] = kSign[a] * v[kCol[a]];
    j.col(3 + a) = -k_t_inv * e_v;  // ∂T⁻¹ = −T⁻¹·∂T·T⁻¹
  }
  j.block<3, 3>(0, 9).setIdentity();
  return j;
}

namespace {

using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Vector12 = Eigen::Matrix<double, 12, 1>;

Eigen::Matrix3d observation_covariance(const FitObservation& o, const Eigen::Matrix3d& m,
                                       const FitOptions& options) {
  const Eigen::Vector3d sem = o.sem_dps.cwiseMax(options.sem_floor_dps);
  const Eigen::Matrix3d uu = o.up * o.up.transpose();
  const double placement_rad = options.placement_std_deg * std::numbers::pi / 180.0;
  const double r = o.rate_about_up_dps;
  const Eigen::Matrix3d rate_cov =
      o.rate_std_dps * o.rate_std_dps * uu +
      r * r * placement_rad * placement_rad * (Eigen::Matrix3d::Identity() - uu);
  Eigen::Matrix3d cov = m * rate_cov * m.transpose();
  cov.diagonal() += sem.cwiseAbs2();
  return cov;
}

double temperature_offset(const FitObservation& o, const FitOptions& options) {
  return options.temperature_reference_c ? o.temp_c.value_or(*options.temperature_reference_c) -
                                               *options.temperature_reference_c
                                         : 0.0;
}

int width(const FitOptions& options) {
  return options.temperature_reference_c ? 15 : 12;
}

// The regressor of y = M·w + b (+ b1·(T − T0)) in β = (M row x, M row y, M row z, b, b1).
Eigen::MatrixXd regressor(const FitObservation& o, const FitOptions& options) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(3, width(options));
  const Eigen::Vector3d w = o.true_rate_dps();
  const double dt = temperature_offset(o, options);
  for (int r = 0; r < 3; ++r) {
    x.block<1, 3>(r, 3 * r) = w.transpose();
    x(r, 9 + r) = 1;
    if (options.temperature_reference_c) x(r, 12 + r) = dt;
  }
  return x;
}

struct LinearSolution {
  Eigen::Matrix3d m;
  Eigen::Vector3d b;
  Eigen::Vector3d b1 = Eigen::Vector3d::Zero();  // bias per °C, when modelled
  Eigen::MatrixXd beta_covariance;
  std::vector<Eigen::Matrix3d> whiteners;  // the Σ⁻½ this solution minimises χ² under
};

// Generalised least squares on whitened rows: exact, by column-pivoting QR.
LinearSolution solve_gls(const std::vector<const FitObservation*>& obs,
                         const std::vector<Eigen::Matrix3d>& whiteners, const FitOptions& options) {
  const auto rows = static_cast<Eigen::Index>(3 * obs.size());
  Eigen::MatrixXd a(rows, width(options));
  Eigen::VectorXd y(rows);
  for (size_t i = 0; i < obs.size(); ++i) {
    a.middleRows<3>(3 * i) = whiteners[i] * regressor(*obs[i], options);
    y.segment<3>(3 * i) = whiteners[i] * obs[i]->mean_dps;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::VectorXd beta = qr.solve(y);
  LinearSolution s;
  for (int r = 0; r < 3; ++r) s.m.row(r) = beta.segment<3>(3 * r).transpose();
  s.b = beta.segment<3>(9);
  if (options.temperature_reference_c) s.b1 = beta.segment<3>(12);
  s.beta_covariance = (a.transpose() * a).inverse();
  s.whiteners = whiteners;
  return s;
}

Eigen::Matrix3d whitener_of(const Eigen::Matrix3d& cov) {
  const Eigen::Matrix3d l = cov.llt().matrixL();
  return l.inverse();
}

std::vector<Eigen::Matrix3d> whiteners_at(const std::vector<const FitObservation*>& obs,
                                          const Eigen::Matrix3d& m, const FitOptions& options) {
  std::vector<Eigen::Matrix3d> w;
  w.reserve(obs.size());
  for (const auto* o : obs) w.push_back(whitener_of(observation_covariance(*o, m, options)));
  return w;
}

// The closed form: Σ depends on M only through the small rate terms, so two passes suffice;
// the second pass's Σ (at the first pass's M) is the one the whole fit then uses.
LinearSolution linear_fit(const std::vector<const FitObservation*>& obs,
                          const FitOptions& options) {
  LinearSolution s =
      solve_gls(obs, whiteners_at(obs, Eigen::Matrix3d::Identity(), options), options);
  return solve_gls(obs, whiteners_at(obs, s.m, options), options);
}

std::vector<Eigen::Vector3d> true_rates(const std::vector<const FitObservation*>& obs) {
  std::vector<Eigen::Vector3d> w;
  for (const auto* o : obs) w.push_back(o->true_rate_dps());
  return w;
}

bool identifiable_with_dof(const std::vector<const FitObservation*>& obs,
                           const FitOptions& options) {
  if (!(3 * static_cast<int>(obs.size()) > width(options) &&
        check_identifiability(true_rates(obs)).complete))
    return false;
  if (!options.temperature_reference_c) return true;
  // b1 needs the temperature to vary among these steps.
  double lo = 1e300, hi = -1e300;
  for (const auto* o : obs) {
    lo = std::min(lo, temperature_offset(*o, options));
    hi = std::max(hi, temperature_offset(*o, options));
  }
  return hi - lo > 1e-6;
}

// Prediction for a left-out step from a fit of the others, and its standard errors.
struct Prediction {
  Eigen::Vector3d residual;
  Eigen::Vector3d z;
};

Prediction predict_left_out(const FitObservation& left_out,
                            const std::vector<const FitObservation*>& others,
                            const Eigen::Matrix3d& m_full, const FitOptions& options) {
  const LinearSolution s = solve_gls(others, whiteners_at(others, m_full, options), options);
  const Eigen::MatrixXd x = regressor(left_out, options);
  Prediction p;
  p.residual = left_out.mean_dps - s.m * left_out.true_rate_dps() - s.b -
               s.b1 * temperature_offset(left_out, options);
  const Eigen::Matrix3d cov =
      observation_covariance(left_out, m_full, options) + x * s.beta_covariance * x.transpose();
  p.z = p.residual.cwiseQuotient(cov.diagonal().cwiseSqrt());
  return p;
}

std::vector<const FitObservation*> without(const std::vector<const FitObservation*>& obs,
                                           size_t skip) {
  std::vector<const FitObservation*> rest;
  for (size_t i = 0; i < obs.size(); ++i)
    if (i != skip) rest.push_back(obs[i]);
  return rest;
}

// Worst leave-one-out step first, removed, then the next among the rest: a single bad step
// distorts every fit it is in, so judging all steps against fits that contain it would flag
// good steps too.
std::vector<std::string> find_suspects(std::vector<const FitObservation*> obs,
                                       const Eigen::Matrix3d& m_full, const FitOptions& options) {
  std::vector<std::string> suspects;
  while (obs.size() > 1) {
    double worst = 0;
    size_t worst_index = obs.size();
    for (size_t i = 0; i < obs.size(); ++i) {
      const auto rest = without(obs, i);
      if (!identifiable_with_dof(rest, options)) continue;
      const double z = predict_left_out(*obs[i], rest, m_full, options).z.cwiseAbs().maxCoeff();
      if (z > worst) {
        worst = z;
        worst_index = i;
      }
    }
    if (worst_index == obs.size() || worst <= options.suspect_sigma) break;
    suspects.push_back(obs[worst_index]->step_id);
    obs = without(obs, worst_index);
  }
  return suspects;
}

double rms(const std::vector<Eigen::Vector3d>& residuals) {
  if (residuals.empty()) return 0;
  double sum = 0;
  for (const auto& r : residuals) sum += r.squaredNorm();
  return std::sqrt(sum / (3.0 * static_cast<double>(residuals.size())));
}

}  // namespace

Result<FitReport> fit_calibration(const std::vector<FitObservation>& observations,
                                  const FitOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) return bad_input("fit options: " + why);

  std::vector<const FitObservation*> fitted, validated;
  for (const auto& o : observations) {
    if (!o.mean_dps.allFinite() || !o.sem_dps.allFinite() || !std::isfinite(o.rate_about_up_dps))
      return bad_input("step '" + o.step_id +
                       "' has a non-finite mean, standard error or reference rate");
    (o.role == StepRole::kValidate ? validated : fitted).push_back(&o);
  }
  if (options.temperature_reference_c)
    for (const auto* o : fitted)
      if (!o->temp_c)
        return bad_input("step '" + o->step_id +
                         "' has no temperature, but the fit models the bias against it");
  const Identifiability id = check_identifiability(true_rates(fitted));
  if (!id.complete) {
    std::string names;
    for (const auto& n : id.unidentified) names += (names.empty() ? "" : ", ") + n;
    return Error{ErrorCode::kUnidentified,
                 "the plan cannot identify " + names + ": " + id.explanation};
  }

  FitReport report;
  report.method = options.method;
  report.loss = options.loss;
  const LinearSolution linear = linear_fit(fitted, options);
  CalibrationParams params = decompose_sensitivity(linear.m, linear.b);
  report.message = "closed-form generalised least squares";
  const std::vector<Eigen::Matrix3d>& whiteners = linear.whiteners;
  // The model's prediction for an observation, with the temperature term when there is one.
  auto predict = [&](const CalibrationParams& p, const FitObservation& o) -> Eigen::Vector3d {
    return apply_model(p, o.true_rate_dps()) + linear.b1 * temperature_offset(o, options);
  };

  if (options.method == FitMethod::kNlopt) {
    std::vector<detail::WhitenedObservation> wobs;
    for (size_t i = 0; i < fitted.size(); ++i)
      wobs.push_back({fitted[i]->true_rate_dps(),
                      fitted[i]->mean_dps - linear.b1 * temperature_offset(*fitted[i], options),
                      whiteners[i]});
    const ParamVector start = options.nlopt_seed_identity
                                  ? CalibrationParams::identity().to_vector()
                                  : params.to_vector();
    const detail::NloptOutcome refined = detail::refine_with_nlopt(wobs, start, options);
    params = CalibrationParams::from_vector(refined.theta);
    report.termination = refined.termination;
    report.evaluations = refined.evaluations;
    report.message = refined.message;
    if (refined.termination == FitTermination::kFailure)
      return Error{ErrorCode::kBadInput, refined.message};
  }
  report.params = params;
  report.sensitivity = sensitivity_matrix(params);
  report.correction = correction_matrix(params);

  // Residuals, χ², and the Gauss–Newton covariance in θ (robust weights for Huber).
  const int n_params = width(options);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(n_params, n_params);
  std::vector<Eigen::Vector3d> fit_residuals;
  for (size_t i = 0; i < fitted.size(); ++i) {
    const FitObservation& o = *fitted[i];
    StepResidual sr;
    sr.step_id = o.step_id;
    sr.role = o.role;
    sr.residual_dps = o.mean_dps - predict(params, o);
    sr.sigma_dps = observation_covariance(o, report.sensitivity, options).diagonal().cwiseSqrt();
    const Eigen::Vector3d z = whiteners[i] * sr.residual_dps;
    sr.chi2 = z.squaredNorm();
    report.chi2 += sr.chi2;
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(3, n_params);
    j.leftCols<kParamCount>() = prediction_jacobian(params, o.true_rate_dps());
    if (options.temperature_reference_c)
      j.rightCols<3>() = Eigen::Matrix3d::Identity() * temperature_offset(o, options);
    const Eigen::MatrixXd jw = whiteners[i] * j;
    info += jw.transpose() *
            detail::loss_weights(z, options.loss, options.huber_delta).asDiagonal() * jw;
    fit_residuals.push_back(sr.residual_dps);
    report.steps.push_back(sr);
  }
  report.dof = static_cast<int>(3 * fitted.size()) - n_params;
  report.rms_dps = rms(fit_residuals);
  if (report.dof > 0) {
    report.p_value = chi_square_p_value(report.chi2, report.dof);
    double sum2 = 0;
    for (const auto& r : fit_residuals) sum2 += r.squaredNorm();
    report.sigma_dps = std::sqrt(sum2 / report.dof);
    report.covariance_scale = std::max(1.0, report.chi2 / report.dof);
  }
  const Eigen::MatrixXd covariance = info.inverse() * report.covariance_scale;
  report.covariance = covariance.topLeftCorner<kParamCount, kParamCount>();
  if (options.temperature_reference_c) {
    report.temperature =
        TemperatureBias{*options.temperature_reference_c, linear.b1,
                        covariance.bottomRightCorner<3, 3>().diagonal().cwiseSqrt()};
  }
  const double s2 = options.shared_rate_rel_std * options.shared_rate_rel_std;
  report.covariance.block<3, 3>(0, 0) += s2 * params.gain * params.gain.transpose();
  report.std = report.covariance.diagonal().cwiseSqrt();

  // Leave-one-out predictions of every fitted step that the others can still determine.
  std::vector<Eigen::Vector3d> loo;
  for (size_t i = 0; i < fitted.size(); ++i) {
    const auto rest = without(fitted, i);
    if (!identifiable_with_dof(rest, options)) continue;
    const Prediction p = predict_left_out(*fitted[i], rest, report.sensitivity, options);
    report.steps[i].loo_residual_dps = p.residual;
    report.steps[i].loo_z = p.z;
    loo.push_back(p.residual);
  }
  if (!loo.empty()) report.loo_rms_dps = rms(loo);
  report.suspect_steps = find_suspects(fitted, report.sensitivity, options);
  // A step that carries most of a failing χ² is suspect too, even when its neighbours mask it.
  if (report.p_value && *report.p_value < options.p_value_min) {
    for (const StepResidual& sr : report.steps)
      if (sr.chi2 > 0.5 * report.chi2 &&
          std::find(report.suspect_steps.begin(), report.suspect_steps.end(), sr.step_id) ==
              report.suspect_steps.end())
        report.suspect_steps.push_back(sr.step_id);
  }

  // Held-out validation: the honest error of the calibration on data it never saw.
  std::vector<Eigen::Vector3d> validation;
  for (const auto* o : validated) {
    StepResidual sr;
    sr.step_id = o->step_id;
    sr.role = o->role;
    sr.residual_dps = o->mean_dps - predict(params, *o);
    const Eigen::Matrix3d cov = observation_covariance(*o, report.sensitivity, options);
    sr.sigma_dps = cov.diagonal().cwiseSqrt();
    sr.chi2 = (whitener_of(cov) * sr.residual_dps).squaredNorm();
    validation.push_back(sr.residual_dps);
    report.steps.push_back(sr);
  }
  if (!validation.empty()) report.validation_rms_dps = rms(validation);
  return report;
}

}  // namespace gyrocal
