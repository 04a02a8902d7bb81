// Step means a perfect procedure would observe of a known truth, with the stated errors drawn
// at random: the closed-form fits' tests and Monte Carlo checks run on these, not whole runs.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/fit/fit.hpp"
#include "core/model/axis.hpp"
#include "core/model/geometry.hpp"
#include "core/model/plan.hpp"

namespace gyrocal::testing {

inline const CalibrationParams kTruth{{0.990, 0.967, 0.987},
                                      {0.0061, -0.0125, 0.0033, 0.0052, -0.0078, 0.0021},
                                      {0.0227, -0.0218, 0.0543}};

struct Bench {
  double sem_dps = 0.01;
  double placement_deg = 0.0;
  double rate_std_dps = 0.0;
  unsigned seed = 1;
};

// Observations a perfect procedure would make of kTruth, with the stated errors drawn at random.
inline std::vector<FitObservation> observe(const Plan& plan, const Bench& bench,
                                           const CalibrationParams& truth = kTruth) {
  std::mt19937_64 rng(bench.seed);
  std::normal_distribution<double> normal;
  std::vector<FitObservation> out;
  for (const Step& step : plan.steps) {
    FitObservation o;
    o.step_id = step.id;
    o.role = step.role;
    o.up = up_axis(step);
    o.rate_about_up_dps = nominal_rate_about_up_dps(plan, step);
    o.rate_std_dps = step.role == StepRole::kStatic ? 0 : bench.rate_std_dps;
    const double true_rate = o.rate_about_up_dps + o.rate_std_dps * normal(rng);
    // Tilted by σ_p per direction across u: a rotation vector of two independent normals.
    const auto [e1, e2] = across_axes(o.up);
    const double sigma_rad = bench.placement_deg * std::numbers::pi / 180;
    const Eigen::Vector3d rotation = sigma_rad * (normal(rng) * e1 + normal(rng) * e2);
    const Eigen::Vector3d u_true =
        rotation.norm() > 0
            ? Eigen::AngleAxisd(rotation.norm(), rotation.normalized()).toRotationMatrix() * o.up
            : o.up;
    o.sem_dps = Eigen::Vector3d::Constant(bench.sem_dps);
    o.mean_dps = apply_model(truth, true_rate * u_true) +
                 bench.sem_dps * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    out.push_back(o);
  }
  return out;
}

inline FitOptions options_for(const Bench& bench) {
  FitOptions o;
  o.placement_std_deg = bench.placement_deg;
  return o;
}

// The seed plan plus the same steps with the cube turned over: biases well determined.
inline Plan flipped_plan() {
  Plan plan = seed_plan();
  for (size_t i = 0, n = plan.steps.size(); i < n; ++i) {
    Step s = plan.steps[i];
    s.id = "flip-" + s.id;
    s.principal.sign = -1;
    plan.steps.push_back(s);
  }
  return plan;
}

// The seed's nine steps and a still one, z up, for the bias and the noise.
inline Plan seed_plan_with_still_step(double duration_s) {
  Plan plan = seed_plan();
  Step still;
  still.id = "still";
  still.principal = *parse_axis("z");
  still.secondary = *parse_axis("y");
  still.role = StepRole::kStatic;
  still.duration_s = duration_s;
  plan.steps.push_back(still);
  return plan;
}

}  // namespace gyrocal::testing
