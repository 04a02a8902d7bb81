// The parameters JSON (docs/json.md): the contract `run --json`, `fit --json` and
// `export --format json` share, and session.json's "fit".
#pragma once

#include <nlohmann/json.hpp>

#include "core/fit/fit.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

nlohmann::json fit_to_json(const FitReport& report, const SessionData& session);

// The same document when nothing could be fitted: every fit field null, the steps as captured
// (none without a session), and `error: {code, message}`. A script always gets one document.
nlohmann::json failure_to_json(const Error& error, const SessionData* session);

// Parameters back from that JSON (gain, alpha_rad, bias_dps, std), for exporters.
struct ExportedFit {
  CalibrationParams params;
  ParamVector std = ParamVector::Zero();
  std::optional<TemperatureBias> temperature;
  nlohmann::json json;
};
Result<ExportedFit> fit_from_json(const nlohmann::json& j);

}  // namespace gyrocal
