// The gyro's parameters out of a fit document (docs/json.md), and the check every end-to-end
// test of the simulated bench makes of them: the simulator's truth within four of the fit's
// own standard errors.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "core/model/model.hpp"
#include "io/sources/sim_config.hpp"

namespace gyrocal::testing {

// The twelve parameters of `fit` (or of its `block`: "std" for their standard errors).
inline ParamVector theta_of(const nlohmann::json& fit, const char* block = nullptr) {
  const nlohmann::json& b = block ? fit.at(block) : fit;
  ParamVector t;
  for (int i = 0; i < 3; ++i) t[i] = b.at("gain").at(i).get<double>();
  for (int i = 0; i < 6; ++i)
    t[3 + i] = b.at("alpha_rad").at(std::string(kAlphaNames[i])).get<double>();
  for (int i = 0; i < 3; ++i) t[9 + i] = b.at("bias_dps").at(i).get<double>();
  return t;
}

inline void expect_truth_within_4_sigma(const nlohmann::json& fit, const std::string& what) {
  const ParamVector truth = SimConfig{}.truth.to_vector();
  const ParamVector z = (theta_of(fit) - truth).cwiseQuotient(theta_of(fit, "std"));
  for (int i = 0; i < kParamCount; ++i)
    EXPECT_LT(std::abs(z[i]), 4.0) << what << ": " << kParamNames[i];
}

}  // namespace gyrocal::testing
