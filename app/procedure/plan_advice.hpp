// The plan advisor's figures for the command line and the wizard: the noise and placement a
// prediction assumes (given, or measured in a session), the prediction as text and JSON, and
// the step that would bring a parameter within its tolerance.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/design/accel_advisor.hpp"
#include "core/design/plan_advisor.hpp"
#include "core/fit/fit.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

// What a prediction assumes, and where each figure came from ("a session's 9 steps").
struct AdvisorInputs {
  PredictionInputs prediction;
  std::string noise_origin, placement_origin, reference_origin;
  // The accelerometer's white noise (g/√Hz): its static windows' in a session, else assumed.
  double accel_density_g_per_sqrt_hz = kAssumedAccelDensityGPerSqrtHz;
  std::string accel_noise_origin = "assumed: an MPU-class part";
};

// The noise is one of: a per-sample std at a rate (σ/√rate is the density), a datasheet
// density, or a session's measured noise (its steps' standard errors × √duration) and
// placement (its fit's estimate); otherwise 0.03 °/s/√Hz, said to be assumed.
struct NoiseChoice {
  std::optional<double> noise_dps, rate_hz, density;
  std::optional<std::string> session_dir;
  std::optional<double> placement_deg;
};
Result<AdvisorInputs> advisor_inputs(const Plan& plan, const NoiseChoice& choice);
// The figures measured in a session (for `run` and the wizard); before a step is measured, a
// source with a magnetometer is assumed to measure each step's rate to ±0.003 % (what a 20 s step
// of the simulated bench gives).
AdvisorInputs advisor_inputs_from(const SessionData& session, bool has_magnetometer = false);

std::string prediction_text(const Plan& plan, const AdvisorInputs& in, const PlanPrediction& p);
// The accelerometer's prediction in words: its poses and noise, the worst standard error of each
// group against its tolerance, and, when one is beyond it, what three flipped static poses
// would bring; or why the plan cannot calibrate it.
std::vector<std::string> accel_prediction_lines(const Plan& plan, const AdvisorInputs& in);
nlohmann::json accel_prediction_json(const Plan& plan, const AdvisorInputs& in);
nlohmann::json prediction_json(const Plan& plan, const AdvisorInputs& in, const PlanPrediction& p);

// The plan completed by the advisor (complete_plan: every placement, steps as long as the
// plan's longest, kDefaultSetupS to place each), and what it adds in words ("add a static step
// (20 s, the platter stopped) (1.3 min with placing): predicted gains ±…, angles ±…, biases ±…,
// every parameter within its tolerance"); empty when it adds nothing.
Result<PlanCompletion> completion_of(const Plan& plan, const PredictionInputs& in);
std::string completion_text(const PlanCompletion& completion);

// The fit's precision_fix (core/fit/fit.hpp) for a session: the added step that would bring a
// parameter within its tolerance, predicted from the noise the session measured and the
// placement error the fit estimates, or what limits it.
using PrecisionFix = std::function<std::string(int k, const FitReport& report)>;
PrecisionFix precision_fix_for(const SessionData& session);
// Before anything is captured, from one prediction of the plan: its predicted standard errors
// in one line, the worst of each group ("plan 'default' predicts gains ±4.3e-05, angles
// ±0.00074 rad, biases ±0.0012 °/s (noise …)"), and one warning per group of weak parameters
// with the step that would fix it.
struct PredictedAdvice {
  std::string summary;
  std::vector<std::string> warnings;
  bool completes = false;  // the last warning is the advisor's completion of the plan
};
PredictedAdvice predicted_advice(const Plan& plan, const AdvisorInputs& in);

}  // namespace gyrocal
