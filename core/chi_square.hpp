// The χ² distribution's upper tail, for fit p-values.
#pragma once

namespace gyrocal {

// Q(a, x) = Γ(a, x) / Γ(a), the regularised upper incomplete gamma function (a > 0, x ≥ 0).
double regularized_gamma_q(double a, double x);

// P(χ²_dof ≥ chi2): the probability that noise alone gives a χ² at least this large.
double chi_square_p_value(double chi2, int dof);

}  // namespace gyrocal
