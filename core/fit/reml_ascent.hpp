// The restricted likelihood's maximum over variance components θ, for both fits that estimate
// them: one component on block-diagonal steps (variance_component.hpp) and several on a dense
// covariance (dense_reml.hpp). Each evaluates ℓ_R(θ) its own way; the climb is this one.
//
// Newton's step where the observed information −∂²ℓ_R/∂θ² is positive definite, converging in
// three to five steps; Fisher scoring's (the expected information ½ tr(P·S_a·P·S_b), never
// indefinite) elsewhere, which alone creeps toward a bias walk's K² by a constant fraction a
// step. Each component is held at its bound 0 while its score pushes it below (or is free below
// 0, Bound), with step halving; a component not estimated stays where it was given. The
// maximum is reached when it lies within 10⁻⁶ of a standard error of θ, or when a step moves
// no component by more than its tolerance.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "core/base/invariant.hpp"

namespace gyrocal {

// Where an estimated component may go. kZero: to its bound 0, as a variance must.
// kPositiveDefinite: below 0 as far as V stays positive definite, the unrestricted estimate. The
// p-value's statistic is χ² at the unrestricted estimate: at the bound, the restricted χ² has a
// different distribution when the true component is 0 (half the draws held at 0, their excess not
// absorbed) than when it is just above, and a bootstrap at the one cannot stand for the other;
// the unrestricted χ² has nearly the same distribution at both.
enum class Bound { kZero, kPositiveDefinite };

// What the climb reads of an evaluation of ℓ_R at θ (ok false: V or XᵀV⁻¹X not positive
// definite there, a point the climb steps back from).
struct RemlPoint {
  bool ok = false;
  double log_lik = 0;
  Eigen::VectorXd score;     // ∂ℓ_R/∂θ: ½(yᵀP·S_k·Py − tr P·S_k)
  Eigen::MatrixXd expected;  // ½ tr(P·S_a·P·S_b)
  Eigen::MatrixXd observed;  // yᵀP·S_a·P·S_b·Py − ½ tr(P·S_a·P·S_b)
};

template <class Evaluation>
struct RemlMaximum {
  Eigen::VectorXd theta;
  Evaluation at;  // the evaluation at theta
  int iterations = 0;
};

// θ from `start`, moving the components with `estimate[k]` within `bound`; `evaluate(θ, d)`
// returns an Evaluation that is a RemlPoint, with the derivatives where d. `tolerance[k]`: a move
// of component k that changes nothing reported (a millionth of where it starts to be felt).
template <class Evaluation, class Evaluate>
RemlMaximum<Evaluation> maximise_reml(const Evaluate& evaluate, const Eigen::VectorXd& start,
                                      const std::vector<bool>& estimate, Bound bound,
                                      const Eigen::VectorXd& tolerance) {
  GYROCAL_INVARIANT(estimate.size() == static_cast<size_t>(start.size()) &&
                    tolerance.size() == start.size());
  const bool at_zero = bound == Bound::kZero;
  const Eigen::Index k = start.size();
  RemlMaximum<Evaluation> out{at_zero ? Eigen::VectorXd(start.cwiseMax(0.0)) : start, {}, 0};
  out.at = evaluate(out.theta, true);
  for (; out.iterations < 100 && out.at.ok; ++out.iterations) {
    // The components that move: estimated, and not held at 0 by a score that pushes below.
    std::vector<Eigen::Index> free;
    for (Eigen::Index c = 0; c < k; ++c)
      if (estimate[static_cast<size_t>(c)] &&
          !(at_zero && out.theta[c] == 0 && out.at.score[c] <= 0))
        free.push_back(c);
    if (free.empty()) break;
    const auto nf = static_cast<Eigen::Index>(free.size());
    Eigen::VectorXd score(nf);
    Eigen::MatrixXd observed(nf, nf), expected(nf, nf);
    for (Eigen::Index a = 0; a < nf; ++a) {
      const Eigen::Index fa = free[static_cast<size_t>(a)];
      score[a] = out.at.score[fa];
      for (Eigen::Index b = 0; b < nf; ++b) {
        const Eigen::Index fb = free[static_cast<size_t>(b)];
        observed(a, b) = out.at.observed(fa, fb);
        expected(a, b) = out.at.expected(fa, fb);
      }
    }
    const auto positive = [](const Eigen::LDLT<Eigen::MatrixXd>& f) {
      return f.info() == Eigen::Success && (f.vectorD().array() > 0).all();
    };
    Eigen::LDLT<Eigen::MatrixXd> ldlt(observed);
    if (!positive(ldlt)) ldlt.compute(expected);
    if (!positive(ldlt)) break;
    const Eigen::VectorXd step = ldlt.solve(score);
    // Converged: the maximum lies within 10⁻⁶ of a standard error of θ in every direction.
    if (score.dot(step) < 1e-12) break;
    Eigen::VectorXd next = out.theta;
    for (Eigen::Index a = 0; a < nf; ++a) next[free[static_cast<size_t>(a)]] += step[a];
    if (at_zero) next = next.cwiseMax(0.0);
    if (next == out.theta) break;
    // A move that changes nothing reported: within every component's tolerance of θ.
    const auto negligible = [&](const Eigen::VectorXd& to) {
      return ((to - out.theta).array().abs() <= tolerance.array() + 1e-6 * to.array().abs()).all();
    };
    Evaluation en = evaluate(next, true);
    // The halving's trial points need ℓ_R alone (a third of the work: no P); near the maximum,
    // where rounding leaves ℓ_R flat, the halving ends once the step is negligible.
    bool halved = false;
    for (int halve = 0; halve < 40 && (!en.ok || en.log_lik < out.at.log_lik); ++halve) {
      next = 0.5 * (out.theta + next);
      if (negligible(next)) break;
      en = evaluate(next, false);
      halved = true;
    }
    if (!en.ok || en.log_lik < out.at.log_lik) break;
    if (halved) en = evaluate(next, true);
    if (!en.ok) break;
    const bool converged = negligible(next);
    out.theta = next;
    out.at = std::move(en);
    if (converged) break;
  }
  return out;
}

}  // namespace gyrocal
