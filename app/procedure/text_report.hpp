// The human-readable fit report `run` and `fit` print when not asked for JSON.
#pragma once

#include <string>
#include <vector>

#include "core/base/sample.hpp"
#include "core/fit/fit.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

std::string format_fit_report(const FitReport& report, const SessionData& session);
// The verdict's line in that report: "verdict: trustworthy", "verdict: NOT trustworthy", ...
std::string verdict_line(const Verdict& verdict);
// The accelerometer's and the magnetometer's calibrations from the session's steps, a line
// each ("accelerometer: trustworthy · gains ±…"), their reasons below when not trustworthy,
// or why there is none.
std::vector<std::string> sensor_lines(const SessionData& session);
// Its precision, a group each: "precision: gains ok (±0.0013 ≤ 0.002), angles ok (…), biases
// BEYOND tolerance (±0.26 > 0.02 °/s)".
std::string precision_line(const Verdict& verdict);
// The channels a source delivers: "gyro, accelerometer, magnetometer, temperature".
std::string channels_text(const Channels& channels);
// A session's device record in words, as the wizard's start screen says it: "50 Hz declared;
// gyro, accelerometer, magnetometer, temperature; full scale ±2000 °/s" ("not recorded" for a
// session without one; a figure it lacks is left out).
std::string device_text(const nlohmann::json& device);
// The bias's wander as the fit modelled it, one line without a newline.
std::string bias_drift_text(const BiasDriftEstimate& drift);
std::string format_step_line(const StepRecord& record, const Step& step);

}  // namespace gyrocal
