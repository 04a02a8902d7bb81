#include "core/fit/dense_reml.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "core/fit/reml_ascent.hpp"
#include "core/fit/variance_component.hpp"

namespace gyrocal {

namespace {

// One evaluation of the restricted likelihood at θ, with its derivatives when asked.
struct Evaluation : RemlPoint {
  double chi2 = 0;
  Eigen::VectorXd beta;
};

// Whether a shape is block diagonal in 3 × 3 blocks (a step's own component, as the placement
// error's): P·S then costs 9n² instead of n³, where the fit spends most of its time.
bool block_diagonal(const Eigen::MatrixXd& s) {
  if (s.rows() % 3 != 0) return false;
  for (Eigen::Index c = 0; c < s.cols(); ++c)
    for (Eigen::Index r = 0; r < s.rows(); ++r)
      if (r / 3 != c / 3 && s(r, c) != 0) return false;
  return true;
}

// Whether a shape is one matrix D between steps, the same for each axis and none between axes
// (S(3i+r, 3j+c) = D(i, j)·δ_rc: the bias's walk, core/fit/bias_drift.hpp). P·S is then three
// products of a third of the columns by D, a ninth of the work of the dense product each.
bool per_axis(const Eigen::MatrixXd& s) {
  if (s.rows() % 3 != 0) return false;
  for (Eigen::Index c = 0; c < s.cols(); ++c)
    for (Eigen::Index r = 0; r < s.rows(); ++r)
      if (r % 3 != c % 3 ? s(r, c) != 0 : s(r, c) != s(r - r % 3, c - c % 3)) return false;
  return true;
}

// One axis's columns of a 3n-column matrix: every third column from `axis`.
using AxisColumns = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using ConstAxisColumns = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

Eigen::MatrixXd times_shape(const Eigen::MatrixXd& p, const Eigen::MatrixXd& s) {
  Eigen::MatrixXd out(p.rows(), s.cols());
  if (block_diagonal(s)) {
    for (Eigen::Index b = 0; b < s.cols(); b += 3)
      out.middleCols<3>(b).noalias() = p.middleCols<3>(b) * s.block<3, 3>(b, b);
    return out;
  }
  if (per_axis(s)) {
    const Eigen::Index steps = s.cols() / 3, rows = p.rows();
    Eigen::MatrixXd d(steps, steps);
    for (Eigen::Index j = 0; j < steps; ++j)
      for (Eigen::Index i = 0; i < steps; ++i) d(i, j) = s(3 * i, 3 * j);
    for (Eigen::Index axis = 0; axis < 3; ++axis) {
      const Eigen::OuterStride<> every_third(3 * rows);
      AxisColumns(out.data() + axis * rows, rows, steps, every_third).noalias() =
          ConstAxisColumns(p.data() + axis * rows, rows, steps, every_third) * d;
    }
    return out;
  }
  out.noalias() = p * s;
  return out;
}

Evaluation evaluate(const DenseModel& m, const Eigen::VectorXd& y, const Eigen::VectorXd& theta,
                    bool derivatives) {
  Evaluation e;
  const Eigen::LLT<Eigen::MatrixXd> v_llt(covariance_at(m, theta));
  if (v_llt.info() != Eigen::Success) return e;
  const Eigen::MatrixXd vi_x = v_llt.solve(m.x);
  const Eigen::MatrixXd f = m.x.transpose() * vi_x;
  const Eigen::LLT<Eigen::MatrixXd> f_llt(f);
  if (f_llt.info() != Eigen::Success) return e;
  const Eigen::VectorXd vi_y = v_llt.solve(y);
  e.beta = f_llt.solve(m.x.transpose() * vi_y);
  const Eigen::VectorXd py = vi_y - vi_x * e.beta;  // P·y
  e.chi2 = y.dot(py);
  const double log_det_v = 2 * v_llt.matrixLLT().diagonal().array().log().sum();
  const double log_det_f = 2 * f_llt.matrixLLT().diagonal().array().log().sum();
  e.log_lik = -0.5 * (log_det_v + log_det_f + e.chi2);
  e.ok = true;
  if (!derivatives) return e;
  const auto k = static_cast<Eigen::Index>(m.shapes.size());
  const Eigen::Index n = y.size();
  const Eigen::MatrixXd p =
      v_llt.solve(Eigen::MatrixXd::Identity(n, n)) - vi_x * f_llt.solve(vi_x.transpose());
  std::vector<Eigen::MatrixXd> ps;
  for (const auto& s : m.shapes) ps.push_back(times_shape(p, s));
  // S_k·P·y, and P·S_k·P·y = (P·S_k)·(P·y): the observed information's vectors.
  std::vector<Eigen::VectorXd> s_py, p_s_py;
  for (size_t c = 0; c < m.shapes.size(); ++c) {
    s_py.push_back(m.shapes[c] * py);
    p_s_py.push_back(ps[c] * py);
  }
  e.score.resize(k);
  e.expected.resize(k, k);
  e.observed.resize(k, k);
  for (Eigen::Index a = 0; a < k; ++a) {
    const auto ia = static_cast<size_t>(a);
    e.score[a] = 0.5 * (py.dot(s_py[ia]) - ps[ia].trace());
    for (Eigen::Index b = a; b < k; ++b) {
      const auto ib = static_cast<size_t>(b);
      e.expected(a, b) = e.expected(b, a) = 0.5 * ps[ia].cwiseProduct(ps[ib].transpose()).sum();
      e.observed(a, b) = e.observed(b, a) = s_py[ia].dot(p_s_py[ib]) - e.expected(a, b);
    }
  }
  return e;
}

// Where a component starts to be felt: the smallest ratio of the known variance to its shape
// along the diagonal. A move a millionth of that changes nothing that is reported.
double scale_of(const DenseModel& m, const Eigen::MatrixXd& shape) {
  double scale = 1e300;
  for (Eigen::Index i = 0; i < shape.rows(); ++i)
    if (shape(i, i) > 0) scale = std::min(scale, m.a(i, i) / shape(i, i));
  return scale < 1e300 ? scale : 1.0;
}

RemlMaximum<Evaluation> maximise(const DenseModel& m, const Eigen::VectorXd& start,
                                 const std::vector<bool>& estimate, Bound bound) {
  Eigen::VectorXd tolerance(start.size());
  for (Eigen::Index c = 0; c < start.size(); ++c)
    tolerance[c] = 1e-6 * scale_of(m, m.shapes[static_cast<size_t>(c)]);
  const auto at = [&m](const Eigen::VectorXd& theta, bool derivatives) {
    return evaluate(m, m.y, theta, derivatives);
  };
  return maximise_reml<Evaluation>(at, start, estimate, bound, tolerance);
}

DenseFit finish(const DenseModel& m, const Eigen::VectorXd& theta, const Evaluation& e) {
  DenseFit fit;
  if (!e.ok) return fit;
  fit.ok = true;
  fit.theta = theta;
  fit.beta = e.beta;
  fit.chi2 = e.chi2;
  const Eigen::LLT<Eigen::MatrixXd> v_llt(covariance_at(m, theta));
  fit.beta_cov = inverse_normal_matrix(v_llt.matrixL().solve(m.x));
  fit.theta_cov = Eigen::MatrixXd::Zero(theta.size(), theta.size());
  return fit;
}

bool usable(const DenseModel& m) {
  const Eigen::Index n = m.y.size();
  if (n == 0 || m.x.rows() != n || m.a.rows() != n || m.a.cols() != n) return false;
  return std::all_of(m.shapes.begin(), m.shapes.end(),
                     [n](const Eigen::MatrixXd& s) { return s.rows() == n && s.cols() == n; });
}

}  // namespace

Eigen::MatrixXd covariance_at(const DenseModel& model, const Eigen::VectorXd& theta) {
  Eigen::MatrixXd v = model.a;
  for (size_t k = 0; k < model.shapes.size(); ++k)
    v += theta[static_cast<Eigen::Index>(k)] * model.shapes[k];
  return v;
}

RemlPoint dense_reml_point(const DenseModel& model, const Eigen::VectorXd& theta) {
  if (!usable(model)) return {};
  return evaluate(model, model.y, theta, true);
}

DenseFit solve_dense_at(const DenseModel& model, const Eigen::VectorXd& theta) {
  if (!usable(model)) return {};
  return finish(model, theta, evaluate(model, model.y, theta, false));
}

DenseFit fit_dense_reml(const DenseModel& model, const Eigen::VectorXd& start,
                        const std::vector<bool>& estimate, Bound bound) {
  if (!usable(model) || estimate.size() != model.shapes.size()) return {};
  const RemlMaximum<Evaluation> max = maximise(model, start, estimate, bound);
  DenseFit fit = finish(model, max.theta, max.at);
  if (!fit.ok) return fit;
  fit.iterations = max.iterations;
  // The standard errors from the inverse information of the components that are estimated.
  std::vector<Eigen::Index> est;
  for (size_t c = 0; c < estimate.size(); ++c)
    if (estimate[c]) est.push_back(static_cast<Eigen::Index>(c));
  const auto ne = static_cast<Eigen::Index>(est.size());
  Eigen::MatrixXd info(ne, ne);
  for (Eigen::Index a = 0; a < ne; ++a)
    for (Eigen::Index b = 0; b < ne; ++b)
      info(a, b) = max.at.expected(est[static_cast<size_t>(a)], est[static_cast<size_t>(b)]);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(info);
  if (ne > 0 && lu.isInvertible()) {
    const Eigen::MatrixXd cov = lu.inverse();
    for (Eigen::Index a = 0; a < ne; ++a)
      for (Eigen::Index b = 0; b < ne; ++b)
        fit.theta_cov(est[static_cast<size_t>(a)], est[static_cast<size_t>(b)]) = cov(a, b);
  }
  return fit;
}

}  // namespace gyrocal
