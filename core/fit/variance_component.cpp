#include "core/fit/variance_component.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace gyrocal {

namespace {

// One evaluation of the restricted likelihood at λ, with its derivatives when asked.
struct Evaluation : RemlPoint {
  double chi2 = 0;
  Eigen::VectorXd beta;
};

// Σ over blocks of c_i ⊗ (z_i z_iᵀ) into `out` (3q × 3q).
template <int Q>
void add_kron(Eigen::Matrix<double, 3 * Q, 3 * Q>& out, const Eigen::Matrix3d& c,
              const Eigen::Matrix<double, Q, Q>& zz) {
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) out.template block<Q, Q>(Q * r, Q * k) += c(r, k) * zz;
}

template <int Q>
Evaluation evaluate_q(const std::vector<VarianceBlock>& blocks,
                      const std::vector<Eigen::Vector3d>& ys, double lambda, bool derivatives) {
  using MatrixP = Eigen::Matrix<double, 3 * Q, 3 * Q>;
  using VectorP = Eigen::Matrix<double, 3 * Q, 1>;
  using VectorQ = Eigen::Matrix<double, Q, 1>;
  Evaluation e;
  MatrixP f = MatrixP::Zero(), h = MatrixP::Zero(), gg = MatrixP::Zero();
  VectorP g = VectorP::Zero();
  double log_det_v = 0, tr_wb = 0, tr_wbwb = 0;
  std::vector<Eigen::Matrix3d> w(blocks.size());
  for (size_t i = 0; i < blocks.size(); ++i) {
    const Eigen::Matrix3d v = blocks[i].a + lambda * blocks[i].b;
    // Positive definite by Sylvester's criterion; a 3 × 3 inverse in closed form.
    const double det = v.determinant();
    if (!(v(0, 0) > 0 && v(0, 0) * v(1, 1) - v(0, 1) * v(1, 0) > 0 && det > 0)) return e;
    log_det_v += std::log(det);
    w[i] = v.inverse();
    const VectorQ z = blocks[i].z;
    const Eigen::Matrix<double, Q, Q> zz = z * z.transpose();
    add_kron<Q>(f, w[i], zz);
    const Eigen::Vector3d wy = w[i] * ys[i];
    for (int r = 0; r < 3; ++r) g.template segment<Q>(Q * r) += wy[r] * z;
    if (derivatives) {
      const Eigen::Matrix3d wb = w[i] * blocks[i].b;
      tr_wb += wb.trace();
      tr_wbwb += (wb * wb).trace();
      const Eigen::Matrix3d wbw = wb * w[i];
      add_kron<Q>(h, wbw, zz);
      add_kron<Q>(gg, wb * wbw, zz);  // W B W B W
    }
  }
  const Eigen::LLT<MatrixP> f_llt(f);
  if (f_llt.info() != Eigen::Success) return e;
  const VectorP beta = f_llt.solve(g);
  e.beta = beta;
  // yᵀPBPy = Σ (Py)_iᵀ·B_i·(Py)_i, and with u = B·P·y, yᵀPBPBPy = uᵀ·P·u = Σ u_iᵀW_iu_i − cᵀF⁻¹c,
  // c = Σ XᵢᵀWᵢuᵢ: the observed information's term.
  double ypbpy = 0, uwu = 0;
  VectorP c = VectorP::Zero();
  for (size_t i = 0; i < blocks.size(); ++i) {
    const VectorQ z = blocks[i].z;
    Eigen::Vector3d r;
    for (int k = 0; k < 3; ++k) r[k] = ys[i][k] - z.dot(beta.template segment<Q>(Q * k));
    const Eigen::Vector3d pe = w[i] * r;  // (P·y)_i
    e.chi2 += r.dot(pe);
    if (derivatives) {
      const Eigen::Vector3d u = blocks[i].b * pe;
      const Eigen::Vector3d wu = w[i] * u;
      ypbpy += pe.dot(u);
      uwu += u.dot(wu);
      for (int k = 0; k < 3; ++k) c.template segment<Q>(Q * k) += wu[k] * z;
    }
  }
  e.log_lik = -0.5 * (log_det_v + 2 * std::log(f_llt.matrixLLT().diagonal().prod()) + e.chi2);
  e.ok = true;
  if (!derivatives) return e;
  // tr(PB) = Σ tr(W B) − tr(F⁻¹H),  tr(PBPB) = Σ tr(WBWB) − 2 tr(F⁻¹G) + tr(F⁻¹H F⁻¹H),
  // with H = Σ XᵀWBWX and G = Σ XᵀWBWBWX.
  const MatrixP f_inv = f_llt.solve(MatrixP::Identity());
  const MatrixP fh = f_inv.lazyProduct(h);
  const double tr_pb = tr_wb - fh.trace();
  const double tr_pbpb =
      tr_wbwb - 2 * f_inv.cwiseProduct(gg).sum() + fh.cwiseProduct(fh.transpose()).sum();
  const double information = 0.5 * tr_pbpb;
  e.score = Eigen::VectorXd::Constant(1, 0.5 * (ypbpy - tr_pb));
  e.expected = Eigen::MatrixXd::Constant(1, 1, information);
  e.observed = Eigen::MatrixXd::Constant(1, 1, uwu - c.dot(f_llt.solve(c)) - information);
  return e;
}

Evaluation evaluate(const std::vector<VarianceBlock>& blocks,
                    const std::vector<Eigen::Vector3d>& ys, double lambda, bool derivatives) {
  return blocks.front().z.size() == 4 ? evaluate_q<4>(blocks, ys, lambda, derivatives)
                                      : evaluate_q<5>(blocks, ys, lambda, derivatives);
}

std::vector<Eigen::Vector3d> observed(const std::vector<VarianceBlock>& blocks) {
  std::vector<Eigen::Vector3d> ys;
  ys.reserve(blocks.size());
  for (const auto& b : blocks) ys.push_back(b.y);
  return ys;
}

// The λ below which a change no longer matters: the smallest ratio of a block's known
// variance to its λ-shape, where λ starts to be felt.
double lambda_scale(const std::vector<VarianceBlock>& blocks) {
  double scale = 1e300;
  for (const auto& b : blocks)
    if (b.b.trace() > 0) scale = std::min(scale, b.a.trace() / b.b.trace());
  return scale < 1e300 ? scale : 1.0;
}

// λ from `start` within `bound` (core/fit/reml_ascent.hpp): λ and the evaluation there.
RemlMaximum<Evaluation> maximise(const std::vector<VarianceBlock>& blocks,
                                 const std::vector<Eigen::Vector3d>& ys, double start,
                                 Bound bound) {
  const auto at = [&](const Eigen::VectorXd& lambda, bool derivatives) {
    return evaluate(blocks, ys, lambda[0], derivatives);
  };
  return maximise_reml<Evaluation>(at, Eigen::VectorXd::Constant(1, start), {true}, bound,
                                   Eigen::VectorXd::Constant(1, 1e-6 * lambda_scale(blocks)));
}

// (XᵀV⁻¹X)⁻¹ from the QR factor of the whitened rows L_i⁻¹·X_i.
Eigen::MatrixXd beta_covariance(const std::vector<VarianceBlock>& blocks, double lambda) {
  const Eigen::Index p = 3 * blocks.front().z.size();
  Eigen::MatrixXd a(3 * static_cast<Eigen::Index>(blocks.size()), p);
  for (size_t i = 0; i < blocks.size(); ++i) {
    const Eigen::LLT<Eigen::Matrix3d> llt(blocks[i].a + lambda * blocks[i].b);
    a.middleRows<3>(3 * static_cast<Eigen::Index>(i)) =
        llt.matrixL().solve(block_regressor(blocks[i]));
  }
  return inverse_normal_matrix(a);
}

VarianceFit finish(const std::vector<VarianceBlock>& blocks, double lambda, const Evaluation& e) {
  VarianceFit fit;
  if (!e.ok) return fit;
  fit.ok = true;
  fit.lambda = lambda;
  fit.beta = e.beta;
  fit.chi2 = e.chi2;
  fit.beta_cov = beta_covariance(blocks, lambda);
  return fit;
}

}  // namespace

Eigen::MatrixXd inverse_normal_matrix(const Eigen::MatrixXd& a) {
  const Eigen::Index p = a.cols();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::MatrixXd r_inv =
      qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>().solve(
          Eigen::MatrixXd::Identity(p, p));
  const auto& perm = qr.colsPermutation();
  return perm * (r_inv * r_inv.transpose()) * perm.transpose();
}

Eigen::MatrixXd block_regressor(const VarianceBlock& block) {
  const Eigen::Index q = block.z.size();
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(3, 3 * q);
  for (int r = 0; r < 3; ++r) x.block(r, q * r, 1, q) = block.z.transpose();
  return x;
}

namespace {
bool usable(const std::vector<VarianceBlock>& blocks) {
  if (blocks.empty()) return false;
  const Eigen::Index q = blocks.front().z.size();
  return q >= kMinRegressors && q <= kMaxRegressors &&
         std::all_of(blocks.begin(), blocks.end(),
                     [q](const VarianceBlock& b) { return b.z.size() == q; });
}
}  // namespace

VarianceFit solve_gls_at(const std::vector<VarianceBlock>& blocks, double lambda) {
  if (!usable(blocks)) return {};
  return finish(blocks, lambda, evaluate(blocks, observed(blocks), lambda, false));
}

RemlPoint variance_component_point(const std::vector<VarianceBlock>& blocks, double lambda) {
  if (!usable(blocks)) return {};
  return evaluate(blocks, observed(blocks), lambda, true);
}

VarianceFit fit_variance_component(const std::vector<VarianceBlock>& blocks, double lambda_start,
                                   Bound bound) {
  if (!usable(blocks)) return {};
  const RemlMaximum<Evaluation> max = maximise(blocks, observed(blocks), lambda_start, bound);
  VarianceFit fit = finish(blocks, max.theta[0], max.at);
  fit.estimated = true;
  fit.iterations = max.iterations;
  const double information = max.at.ok ? max.at.expected(0, 0) : 0;
  fit.lambda_std = information > 0 ? std::sqrt(1 / information) : 0;
  return fit;
}

}  // namespace gyrocal
