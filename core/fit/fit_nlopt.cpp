#include "core/fit/fit_nlopt.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <nlopt.hpp>

namespace gyrocal::detail {

namespace {

// The stacked residuals y − K·T⁻¹·w − b and their Jacobian −∂/∂θ, unwhitened.
void residuals(const WhitenedSteps& steps, const CalibrationParams& p, Eigen::VectorXd& e,
               Eigen::MatrixXd* jacobian) {
  const Eigen::Matrix3d m = sensitivity_matrix(p);
  const auto n = static_cast<Eigen::Index>(steps.true_rate_dps.size());
  e.resize(3 * n);
  if (jacobian) jacobian->resize(3 * n, kParamCount);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d& w = steps.true_rate_dps[static_cast<size_t>(i)];
    e.segment<3>(3 * i) = steps.mean_dps.segment<3>(3 * i) - m * w - p.bias_dps;
    if (jacobian) jacobian->middleRows<3>(3 * i) = prediction_jacobian(p, w);
  }
}

}  // namespace

double robust_objective(const WhitenedSteps& steps, const ParamVector& theta, FitLoss loss,
                        double delta, ParamVector* gradient) {
  const CalibrationParams p = CalibrationParams::from_vector(theta);
  Eigen::VectorXd e;
  Eigen::MatrixXd j;
  residuals(steps, p, e, gradient ? &j : nullptr);
  const Eigen::VectorXd z = steps.whitener * e;
  Eigen::VectorXd dloss_dz(z.size());  // ∂(2ρ)/∂z
  double total = 0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const double a = std::abs(z[i]);
    if (loss == FitLoss::kL2 || a <= delta) {
      total += z[i] * z[i];
      dloss_dz[i] = 2 * z[i];
    } else {
      total += 2 * delta * (a - 0.5 * delta);
      dloss_dz[i] = 2 * delta * (z[i] > 0 ? 1 : -1);
    }
  }
  if (gradient) *gradient = -(steps.whitener * j).transpose() * dloss_dz;
  return total;
}

namespace {
// The optimiser works in x = Lᵀ·(θ − θ0), where L·Lᵀ is the Gauss–Newton information matrix
// at the start: in x the χ² is close to |x|², so a gain (felt through 200 °/s) and a bias
// (felt through 1) are equally easy to move, and L-BFGS converges in a handful of steps.
struct Context {
  const WhitenedSteps* steps;
  FitLoss loss;
  double delta;
  ParamVector start;
  Eigen::Matrix<double, kParamCount, kParamCount> l_inv_t;  // L⁻ᵀ
  int evaluations = 0;

  ParamVector theta(const double* x) const {
    return start + l_inv_t * Eigen::Map<const ParamVector>(x);
  }
};

double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  ++ctx->evaluations;
  ParamVector g;
  const double f =
      robust_objective(*ctx->steps, ctx->theta(x), ctx->loss, ctx->delta, grad ? &g : nullptr);
  if (grad) Eigen::Map<ParamVector>(grad, n) = ctx->l_inv_t.transpose() * g;
  return f;
}

Eigen::Matrix<double, kParamCount, kParamCount> information(const WhitenedSteps& steps,
                                                            const ParamVector& theta) {
  Eigen::VectorXd e;
  Eigen::MatrixXd j;
  residuals(steps, CalibrationParams::from_vector(theta), e, &j);
  const Eigen::MatrixXd jw = steps.whitener * j;
  return jw.transpose() * jw;
}
}  // namespace

NloptOutcome refine_with_nlopt(const WhitenedSteps& steps, const ParamVector& start,
                               const FitOptions& options) {
  NloptOutcome out;
  out.theta = start;
  // Far from the optimum the information matrix at the start is only an approximation of the
  // curvature: restart from each result, with the preconditioner rebuilt there, until a run
  // moves θ by less than the tolerance.
  constexpr int kMaxRestarts = 8;
  for (int round = 0; round < kMaxRestarts; ++round) {
    Context ctx{&steps, options.loss, options.huber_delta, out.theta, {}};
    const Eigen::LLT<Eigen::Matrix<double, kParamCount, kParamCount>> llt(
        information(steps, out.theta));
    if (llt.info() != Eigen::Success) {
      out.termination = FitTermination::kFailure;
      out.message = "NLopt not started: the information matrix is singular";
      return out;
    }
    ctx.l_inv_t = llt.matrixU().solve(Eigen::Matrix<double, kParamCount, kParamCount>::Identity());
    nlopt::opt opt(nlopt::LD_LBFGS, kParamCount);
    opt.set_min_objective(nlopt_objective, &ctx);
    opt.set_xtol_abs(options.xtol_abs);  // in x, that is in standard errors of θ
    opt.set_ftol_rel(1e-16);
    opt.set_maxeval(std::max(1, options.max_evaluations - out.evaluations));
    std::vector<double> x(kParamCount, 0.0);
    double f = 0;
    try {
      const nlopt::result r = opt.optimize(x, f);
      out.termination = r == nlopt::MAXEVAL_REACHED ? FitTermination::kMaxEvaluations
                                                    : FitTermination::kConverged;
      out.message =
          r == nlopt::MAXEVAL_REACHED ? "NLopt stopped at the evaluation limit" : "NLopt converged";
    } catch (const nlopt::roundoff_limited&) {
      // At the optimum of a well-posed problem round-off is the only limit left: x is usable.
      out.termination = FitTermination::kConverged;
      out.message = "NLopt converged to round-off";
    } catch (const std::runtime_error& e) {
      // L-BFGS's generic failure: its line search found no decrease, which near the optimum of
      // the Huber loss (whose curvature jumps where a residual crosses δ) it can do. x is the
      // best point it found: converged when the gradient there, in the preconditioned x (where
      // the curvature is about I, so the gradient is about the distance to the optimum, in
      // standard errors of θ), is below a ten-thousandth of one; otherwise the next round
      // restarts from it.
      constexpr double kAtOptimum = 1e-4;
      ParamVector g;
      robust_objective(steps, ctx.theta(x.data()), options.loss, options.huber_delta, &g);
      const double distance = (ctx.l_inv_t.transpose() * g).cwiseAbs().maxCoeff();
      if (!(distance < kAtOptimum) && round + 1 == kMaxRestarts) {
        out.termination = FitTermination::kFailure;
        out.message = std::string("NLopt failed: ") + e.what();
        return out;
      }
      out.termination = FitTermination::kConverged;
      out.message = "NLopt converged (its line search stopped at the optimum)";
      if (!(distance < kAtOptimum)) {
        out.theta = ctx.theta(x.data());
        out.evaluations += ctx.evaluations;
        continue;
      }
    } catch (const std::exception& e) {
      out.termination = FitTermination::kFailure;
      out.message = std::string("NLopt failed: ") + e.what();
      return out;
    }
    out.theta = ctx.theta(x.data());
    out.evaluations += ctx.evaluations;
    const double moved = Eigen::Map<const ParamVector>(x.data()).cwiseAbs().maxCoeff();
    if (moved < 1e3 * options.xtol_abs || out.termination == FitTermination::kMaxEvaluations) break;
  }
  return out;
}

}  // namespace gyrocal::detail
