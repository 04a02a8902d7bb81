#include "core/fit/gyro_left_out.hpp"

#include "core/base/units.hpp"

namespace gyrocal::gyro_fit {

namespace {

// Prediction for a left-out step from a fit of the others (σ_p and K re-estimated from them),
// and its standard errors: the step's own noise plus the prediction's. With the drift, the
// others' residuals near it in time also say where its bias has wandered.
struct Prediction {
  Eigen::Vector3d residual;
  Eigen::Vector3d z;
};

Prediction predict_left_out(const FitObservation& left_out,
                            const std::vector<const FitObservation*>& others,
                            const Eigen::Matrix3d& m_full, const FitOptions& options,
                            const DriftModel& drift, const Components& start) {
  Components from = starting_components(what_is_estimated(others, options, drift), options);
  if (from.lambda_estimated) from.lambda = start.lambda;
  if (from.mu_estimated) from.mu = start.mu;
  const Gls g = gls_at(others, m_full, options, drift, from);
  const VarianceBlock b = block_of(left_out, m_full, options, g.k.lambda);
  const Eigen::MatrixXd x = block_regressor(b);
  Prediction p;
  p.residual = b.y - x * g.beta;
  Eigen::Matrix3d cov = own_covariance(left_out, m_full, options, drift, g.k);
  Eigen::MatrixXd x_net = x;
  if (drift.modelled && g.k.mu > 0) {
    const Stacked rest = stacked_at(others, m_full, options, g.k.lambda, drift);
    const Eigen::LLT<Eigen::MatrixXd> v(rest.covariance(g.k));
    const SharedDrift s = shared_drift(left_out, others, drift, g.k.mu, v);
    p.residual -= s.gain * (rest.y - rest.x * g.beta);
    cov -= s.gain * s.c.transpose();
    x_net -= s.gain * rest.x;
  }
  cov += x_net * g.beta_cov * x_net.transpose();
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
// good steps too. `first_round` holds each step's largest |z| left out of all the others (the
// fit's own leave-one-out, computed once), or nothing where it cannot be left out.
std::vector<SuspectStep> find_suspects(std::vector<const FitObservation*> obs,
                                       const Eigen::Matrix3d& m_full, const FitOptions& options,
                                       const DriftModel& drift, const Components& start,
                                       const std::vector<std::optional<double>>& first_round) {
  std::vector<SuspectStep> suspects;
  for (bool first = true; obs.size() > 1; first = false) {
    double worst = 0;
    size_t worst_index = obs.size();
    for (size_t i = 0; i < obs.size(); ++i) {
      std::optional<double> z;
      if (first) {
        z = first_round[i];
      } else if (const auto rest = without(obs, i); identifiable_with_dof(rest, options)) {
        z = predict_left_out(*obs[i], rest, m_full, options, drift, start).z.cwiseAbs().maxCoeff();
      }
      if (!z) continue;
      if (*z > worst) {
        worst = *z;
        worst_index = i;
      }
    }
    if (worst_index == obs.size() || worst <= options.verdict.suspect_sigma) break;
    suspects.push_back({obs[worst_index]->step_id, worst});
    obs = without(obs, worst_index);
  }
  return suspects;
}

// The fine pose check of a rotating step left out of the fit: its prediction residual across u
// is the platter's axis tilted off u by that much of the rate (small angles). Its standard error
// is the prediction's (each axis's residual / z) less the placement error σ_p² that the
// prediction counts for a step's tilt: that is the spread of the tilts, not an error of this
// one's measure.
void add_pose_error(const FitObservation& o, double lambda, StepResidual& r) {
  if (o.rate_about_up_dps == 0 || !r.loo_residual_dps || !r.loo_z) return;
  const Eigen::Vector3d across = r.loo_residual_dps->cross(o.up);
  const double rate = std::abs(o.rate_about_up_dps);
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a)
    sigma[a] = (*r.loo_z)[a] != 0 ? std::abs((*r.loo_residual_dps)[a] / (*r.loo_z)[a]) : 0;
  // The noise across u, one direction of the two.
  double across_var = 0;
  for (int a = 0; a < 3; ++a) across_var += sigma[a] * sigma[a] * (1 - o.up[a] * o.up[a]);
  r.pose_error_deg = across.norm() / rate * kDegPerRad;
  r.pose_error_std_deg =
      std::sqrt(std::max(0.0, across_var / 2 - lambda * rate * rate)) / rate * kDegPerRad;
}

}  // namespace

FitSuspects add_leave_one_out(const std::vector<const FitObservation*>& fitted,
                              const DriftModel& drift, const Components& k,
                              const FitOptions& options, FitReport& report) {
  std::vector<Eigen::Vector3d> loo;
  std::vector<std::optional<double>> loo_max_z(fitted.size());
  for (size_t i = 0; i < fitted.size(); ++i) {
    const auto rest = without(fitted, i);
    if (!identifiable_with_dof(rest, options)) continue;
    const Prediction p = predict_left_out(*fitted[i], rest, report.sensitivity, options, drift, k);
    report.steps[i].loo_residual_dps = p.residual;
    report.steps[i].loo_z = p.z;
    add_pose_error(*fitted[i], k.lambda, report.steps[i]);
    loo_max_z[i] = p.z.cwiseAbs().maxCoeff();
    loo.push_back(p.residual);
  }
  if (!loo.empty()) report.loo_rms_dps = rms(loo);
  FitSuspects suspects;
  suspects.loo = find_suspects(fitted, report.sensitivity, options, drift, k, loo_max_z);
  // A step and its static window are one placement: named once.
  for (const SuspectStep& s : suspects.loo)
    if (std::find(report.suspect_steps.begin(), report.suspect_steps.end(), s.step_id) ==
        report.suspect_steps.end())
      report.suspect_steps.push_back(s.step_id);
  if (report.p_value && *report.p_value < options.verdict.p_value_min) {
    for (const StepResidual& sr : report.steps)
      if (sr.chi2 > 0.5 * report.chi2 &&
          std::find(report.suspect_steps.begin(), report.suspect_steps.end(), sr.step_id) ==
              report.suspect_steps.end()) {
        report.suspect_steps.push_back(sr.step_id);
        suspects.chi2.push_back(sr.step_id);
      }
  }
  return suspects;
}

void add_validation(const std::vector<const FitObservation*>& fitted,
                    const std::vector<const FitObservation*>& validated,
                    const WhitenedSystem& system, const DriftModel& drift, const Components& k,
                    const Predictor& predict, const Eigen::MatrixXd& covariance,
                    const FitOptions& options, FitReport& report) {
  std::vector<Eigen::Vector3d> validation;
  const Eigen::LLT<Eigen::MatrixXd> v_fitted(system.stacked.covariance(k));
  for (const auto* o : validated) {
    StepResidual sr;
    sr.step_id = o->step_id;
    sr.role = o->role;
    sr.residual_dps = o->mean_dps - predict(report.params, *o);
    Eigen::MatrixXd j = full_jacobian(report.params, *o, options);
    Eigen::Matrix3d cov = own_covariance(*o, report.sensitivity, options, drift, k);
    const SharedDrift s = shared_drift(*o, fitted, drift, k.mu, v_fitted);
    sr.residual_dps -= s.gain * system.e_raw;
    cov -= s.gain * s.c.transpose();
    j -= s.gain * system.j_raw;
    cov += j * covariance * j.transpose();
    sr.sigma_dps = cov.diagonal().cwiseSqrt();
    sr.chi2 = (whitener_of(cov) * sr.residual_dps).squaredNorm();
    sr.validation_z = sr.residual_dps.cwiseQuotient(sr.sigma_dps);
    validation.push_back(sr.residual_dps);
    report.steps.push_back(sr);
  }
  if (!validation.empty()) report.validation_rms_dps = rms(validation);
}

}  // namespace gyrocal::gyro_fit
