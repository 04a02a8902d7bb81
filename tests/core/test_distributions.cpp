#include <gtest/gtest.h>

#include <cmath>

#include "core/base/distributions.hpp"

namespace gyrocal {
namespace {

// Critical values from standard χ² tables (e.g. NIST/SEMATECH e-Handbook, table 1.3.6.7.4).
TEST(ChiSquare, MatchesPublishedCriticalValues) {
  EXPECT_NEAR(chi_square_p_value(3.841, 1), 0.05, 1e-4);
  EXPECT_NEAR(chi_square_p_value(6.635, 1), 0.01, 1e-4);
  EXPECT_NEAR(chi_square_p_value(24.996, 15), 0.05, 1e-4);
  EXPECT_NEAR(chi_square_p_value(30.578, 15), 0.01, 1e-4);
  EXPECT_NEAR(chi_square_p_value(7.261, 15), 0.95, 1e-4);
  EXPECT_NEAR(chi_square_p_value(124.342, 100), 0.05, 1e-4);
}

TEST(ChiSquare, QuantileInvertsTheTable) {
  EXPECT_NEAR(chi_square_quantile(0.99, 1), 6.635, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.99, 15), 30.578, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.95, 100), 124.342, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.05, 15), 7.260944, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.5, 2), 2 * std::log(2.0), 1e-9);
  EXPECT_TRUE(std::isnan(chi_square_quantile(1, 3)));
}

TEST(ChiSquare, QuantileAtTheDofOfALongRecord) {
  // An Allan point of an hour at 1 kHz has millions of degrees of freedom: the quantile is
  // Wilson–Hilferty's there, and the CDF at it is p.
  for (const double dof : {3.7, 250.0, 4.2e4, 3.6e6}) {
    for (const double p : {0.158655, 0.841345, 0.999}) {
      const double x = chi_square_quantile(p, dof);
      EXPECT_NEAR(1 - chi_square_p_value(x, dof), p, 1e-9) << dof << " " << p;
    }
  }
  const double z = 0.999999;  // the 84.13 % point is about one sigma up
  EXPECT_NEAR(chi_square_quantile(0.841345, 3.6e6), 3.6e6 + z * std::sqrt(2 * 3.6e6), 2.0);
}

TEST(Polygamma, KnownValues) {
  // ψ(1) = −γ, ψ(1/2) = −γ − 2 ln 2, ψ'(1) = π²/6, ψ'(1/2) = π²/2.
  const double euler = 0.5772156649015329, pi2 = 9.869604401089358;
  EXPECT_NEAR(digamma(1), -euler, 1e-12);
  EXPECT_NEAR(digamma(0.5), -euler - 2 * std::log(2.0), 1e-12);
  EXPECT_NEAR(trigamma(1), pi2 / 6, 1e-12);
  EXPECT_NEAR(trigamma(0.5), pi2 / 2, 1e-12);
  EXPECT_NEAR(digamma(1e6), std::log(1e6) - 0.5e-6, 1e-12);
}

TEST(ChiSquare, ExactForTwoDegreesOfFreedom) {
  for (double x : {0.1, 1.0, 5.0, 40.0})
    EXPECT_NEAR(chi_square_p_value(x, 2), std::exp(-x / 2), 1e-14);
}

TEST(ChiSquare, EdgeCases) {
  EXPECT_EQ(chi_square_p_value(0, 5), 1.0);
  EXPECT_TRUE(std::isnan(chi_square_p_value(1, 0)));
  EXPECT_LT(chi_square_p_value(1000, 10), 1e-100);
}

// Two-sided 95 % and 99 % critical values of Student's t (NIST/SEMATECH e-Handbook, table
// 1.3.6.7.2).
TEST(StudentT, MatchesPublishedCriticalValues) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.975, 5), 2.571, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.975, 14), 2.145, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.995, 15), 2.947, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.975, 100), 1.984, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.95996, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.025, 14), -2.145, 1e-3);
}

TEST(StudentT, CdfIsExactForOneAndTwoDegreesOfFreedom) {
  for (double t : {-3.0, -0.5, 0.0, 0.7, 4.0}) {
    EXPECT_NEAR(student_t_cdf(t, 1), 0.5 + std::atan(t) / M_PI, 1e-13);
    EXPECT_NEAR(student_t_cdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-13);
  }
}

TEST(RegularizedBeta, SymmetryAndKnownValues) {
  EXPECT_NEAR(regularized_beta(2, 3, 0.4), 0.5248, 1e-12);  // 1 − Σ binomial terms
  for (double x : {0.1, 0.5, 0.93})
    EXPECT_NEAR(regularized_beta(2.5, 4, x) + regularized_beta(4, 2.5, 1 - x), 1.0, 1e-13);
}

}  // namespace
}  // namespace gyrocal
