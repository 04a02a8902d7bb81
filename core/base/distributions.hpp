// The distributions behind the fit's statistics: χ² tails for p-values, Student's t for
// intervals whose variance was estimated from the same data.
#pragma once

#include <vector>

namespace gyrocal {

// Q(a, x) = Γ(a, x) / Γ(a), the regularised upper incomplete gamma function (a > 0, x ≥ 0).
double regularized_gamma_q(double a, double x);

// P(χ²_dof ≥ chi2): the probability that noise alone gives a χ² at least this large.
double chi_square_p_value(double chi2, int dof);
// The same for a real, positive number of degrees of freedom (a moment-matched χ²).
double chi_square_p_value(double chi2, double dof);
// The χ² with P(χ²_dof ≥ χ²) = 1 − p, 0 < p < 1: the level a statistic must stay below.
double chi_square_quantile(double p, double dof);

// P(χ² ≥ observed) from a bootstrap's draws of χ²: the empirical tail where the draws are
// dense, beyond them a shifted, scaled χ² matched to the draws' mean, variance and skewness
// (Pearson's three-moment approximation). A χ² whose variance components were re-estimated
// has a floor that a two-moment fit would smear into a left tail it does not have.
double p_value_from_draws(const std::vector<double>& draws, double observed);

// ψ(x) and ψ'(x) for x > 0: the mean and variance of ln(χ²_ν/2) are ψ(ν/2) and ψ'(ν/2).
double digamma(double x);
double trigamma(double x);

// I_x(a, b), the regularised incomplete beta function (a, b > 0, 0 ≤ x ≤ 1).
double regularized_beta(double a, double b, double x);

// P(T ≤ t) for Student's t with `dof` > 0 degrees of freedom (real: a Satterthwaite dof).
double student_t_cdf(double t, double dof);
// The t with P(T ≤ t) = p, 0 < p < 1.
double student_t_quantile(double p, double dof);

}  // namespace gyrocal
