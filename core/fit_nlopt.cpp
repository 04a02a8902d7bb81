#include "core/fit_nlopt.hpp"

#include <cmath>
#include <nlopt.hpp>

namespace gyrocal::detail {

Eigen::Vector3d loss_weights(const Eigen::Vector3d& z, FitLoss loss, double delta) {
  if (loss == FitLoss::kL2) return Eigen::Vector3d::Ones();
  Eigen::Vector3d w;
  for (int i = 0; i < 3; ++i) w[i] = std::abs(z[i]) <= delta ? 1.0 : delta / std::abs(z[i]);
  return w;
}

double robust_objective(const std::vector<WhitenedObservation>& obs, const ParamVector& theta,
                        FitLoss loss, double delta, ParamVector* gradient) {
  const CalibrationParams p = CalibrationParams::from_vector(theta);
  const Eigen::Matrix3d m = sensitivity_matrix(p);
  double total = 0;
  if (gradient) gradient->setZero();
  for (const WhitenedObservation& o : obs) {
    const Eigen::Vector3d z = o.whitener * (o.mean_dps - m * o.true_rate_dps - p.bias_dps);
    Eigen::Vector3d dloss_dz;  // ∂(2ρ)/∂z
    for (int i = 0; i < 3; ++i) {
      const double a = std::abs(z[i]);
      if (loss == FitLoss::kL2 || a <= delta) {
        total += z[i] * z[i];
        dloss_dz[i] = 2 * z[i];
      } else {
        total += 2 * delta * (a - 0.5 * delta);
        dloss_dz[i] = 2 * delta * (z[i] > 0 ? 1 : -1);
      }
    }
    if (gradient)
      *gradient -= (o.whitener * prediction_jacobian(p, o.true_rate_dps)).transpose() * dloss_dz;
  }
  return total;
}

namespace {
struct Context {
  const std::vector<WhitenedObservation>* obs;
  FitLoss loss;
  double delta;
  int evaluations = 0;
};

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  ++ctx->evaluations;
  const ParamVector theta = Eigen::Map<const ParamVector>(x, n);
  ParamVector g;
  const double f = robust_objective(*ctx->obs, theta, ctx->loss, ctx->delta, grad ? &g : nullptr);
  if (grad) Eigen::Map<ParamVector>(grad, n) = g;
  return f;
}
}  // namespace

NloptOutcome refine_with_nlopt(const std::vector<WhitenedObservation>& obs, const ParamVector& start,
                               const FitOptions& options) {
  NloptOutcome out;
  out.theta = start;
  Context ctx{&obs, options.loss, options.huber_delta};
  nlopt::opt opt(nlopt::LD_LBFGS, kParamCount);
  opt.set_min_objective(nlopt_objective, &ctx);
  opt.set_xtol_rel(options.xtol_rel);
  opt.set_ftol_rel(1e-15);
  opt.set_maxeval(options.max_evaluations);
  opt.set_vector_storage(40);
  std::vector<double> x(start.data(), start.data() + kParamCount);
  double f = 0;
  try {
    const nlopt::result r = opt.optimize(x, f);
    out.termination = r == nlopt::MAXEVAL_REACHED ? FitTermination::kMaxEvaluations : FitTermination::kConverged;
    out.message = r == nlopt::MAXEVAL_REACHED ? "NLopt stopped at the evaluation limit" : "NLopt converged";
  } catch (const nlopt::roundoff_limited&) {
    // At the optimum of a well-posed problem round-off is the only limit left: x is usable.
    out.message = "NLopt converged to round-off";
  } catch (const std::exception& e) {
    out.termination = FitTermination::kFailure;
    out.message = std::string("NLopt failed: ") + e.what();
  }
  out.theta = Eigen::Map<const ParamVector>(x.data());
  out.evaluations = ctx.evaluations;
  return out;
}

}  // namespace gyrocal::detail
