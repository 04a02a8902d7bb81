#include "core/design/sequential_information.hpp"

#include <Eigen/Cholesky>

namespace gyrocal {

SequentialInformation::SequentialInformation(double bias_rw_dps_per_sqrt_s)
    : mu_(bias_rw_dps_per_sqrt_s > 0 ? bias_rw_dps_per_sqrt_s * bias_rw_dps_per_sqrt_s : 0.0) {}

// With L the factor of the steps before, the new step's row of the stacked covariance is
// [cᵀ Σ_nn], c = μ·D_{n,i}⊗I₃: the factor grows by [l₂₁ᵀ l₂₂] with L·l₂₁ = c and
// l₂₂·l₂₂ᵀ = Σ_nn − l₂₁ᵀ·l₂₁, and L⁻¹J by l₂₂⁻¹·(J_n − l₂₁ᵀ·L⁻¹J).
SequentialInformation::Innovation SequentialInformation::innovation(const StepTerms& step,
                                                                    const StepSpan& span) const {
  Innovation out;
  const auto n = static_cast<Eigen::Index>(spans_.size());
  Eigen::Matrix3d s = step.cov;
  Eigen::Matrix<double, 3, kParamCount> j = step.jacobian;
  if (mu_ > 0) {
    const double t0 = spans_.empty() ? span.start_s : spans_.front().start_s;
    const Eigen::VectorXd d = bias_drift_row(spans_, span, t0);
    s.diagonal().array() += mu_ * d[n];
    if (n > 0) {
      Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3 * n, 3);
      for (Eigen::Index i = 0; i < n; ++i)
        c.middleRows<3>(3 * i).diagonal().setConstant(mu_ * d[i]);
      const Eigen::MatrixXd l21 = l_.triangularView<Eigen::Lower>().solve(c);
      s -= l21.transpose() * l21;
      j -= l21.transpose() * whitened_;
      out.left = l21.transpose();
    }
  }
  const Eigen::LLT<Eigen::Matrix3d> llt(s);
  if (llt.info() != Eigen::Success) return out;
  out.diagonal = llt.matrixL();
  out.whitened = out.diagonal.triangularView<Eigen::Lower>().solve(j);
  out.ok = true;
  return out;
}

ParamCovariance SequentialInformation::with(const StepTerms& step, const StepSpan& span) const {
  const Innovation in = innovation(step, span);
  if (!in.ok) return information_;
  return information_ + in.whitened.transpose() * in.whitened;
}

void SequentialInformation::append(const StepTerms& step, const StepSpan& span) {
  const Innovation in = innovation(step, span);
  if (!in.ok) return;
  information_ += in.whitened.transpose() * in.whitened;
  const auto n = static_cast<Eigen::Index>(spans_.size());
  spans_.push_back(span);
  if (!(mu_ > 0)) return;  // independent steps: the factor stays block-diagonal, unneeded
  l_.conservativeResize(3 * n + 3, 3 * n + 3);
  l_.topRightCorner(3 * n, 3).setZero();
  if (n > 0) l_.bottomLeftCorner(3, 3 * n) = in.left;
  l_.bottomRightCorner<3, 3>() = in.diagonal;
  whitened_.conservativeResize(3 * n + 3, kParamCount);
  whitened_.bottomRows<3>() = in.whitened;
}

}  // namespace gyrocal
