#include <gtest/gtest.h>

#include <cmath>

#include "core/chi_square.hpp"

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

TEST(ChiSquare, ExactForTwoDegreesOfFreedom) {
  for (double x : {0.1, 1.0, 5.0, 40.0})
    EXPECT_NEAR(chi_square_p_value(x, 2), std::exp(-x / 2), 1e-14);
}

TEST(ChiSquare, EdgeCases) {
  EXPECT_EQ(chi_square_p_value(0, 5), 1.0);
  EXPECT_TRUE(std::isnan(chi_square_p_value(1, 0)));
  EXPECT_LT(chi_square_p_value(1000, 10), 1e-100);
}

}  // namespace
}  // namespace gyrocal
