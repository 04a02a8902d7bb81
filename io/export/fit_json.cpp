#include "io/export/fit_json.hpp"

#include "io/formats/json_text.hpp"

#include <cmath>

namespace gyrocal {

using nlohmann::json;

namespace {
json vec(const Eigen::Vector3d& v) {
  return json::array({v[0], v[1], v[2]});
}
json mat(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}
json alpha_json(const ParamVector& theta) {
  json a = json::object();
  for (int i = 0; i < 6; ++i) a[std::string(kAlphaNames[i])] = theta[3 + i];
  return a;
}
json optional_number(const std::optional<double>& x) {
  return x && std::isfinite(*x) ? json(*x) : json(nullptr);
}
json params_block(const ParamVector& theta) {
  return {{"gain", vec(theta.segment<3>(0))},
          {"alpha_rad", alpha_json(theta)},
          {"bias_dps", vec(theta.segment<3>(9))}};
}

json verdict_json(const Verdict& v) {
  return {{"status", to_string(v.status)},
          {"accepted", v.accepted},
          {"reasons", v.reasons},
          {"warnings", v.warnings}};
}

json optional_vec(const std::optional<Eigen::Vector3d>& v) {
  return v ? vec(*v) : json(nullptr);
}

// Every plan step with what was captured, and its residuals when `report` has them.
json steps_json(const SessionData& session, const FitReport* report) {
  json steps = json::array();
  for (const StepRecord& s : session.steps) {
    const Step* step = session.plan.find_step(s.id);
    json e = {{"id", s.id}, {"status", to_string(s.status)}, {"role", to_string(step->role)}};
    if (s.status != StepStatus::kPending) {
      e["reference_rpm"] = s.reference.rpm();
      e["rpm_source"] = to_string(s.reference.source);
      e["mean_dps"] = vec(s.capture.mean_dps);
      e["sem_dps"] = vec(s.capture.sem_dps);
      e["n"] = s.capture.n;
      if (s.checks) e["checks"] = to_json(*s.checks);
    }
    if (report)
      for (const StepResidual& r : report->steps) {
        if (r.step_id != s.id) continue;
        e["residual_dps"] = vec(r.residual_dps);
        e["sigma_dps"] = vec(r.sigma_dps);
        e["chi2"] = r.chi2;
        e["loo_residual_dps"] = optional_vec(r.loo_residual_dps);
        e["loo_z"] = optional_vec(r.loo_z);
        e["validation_z"] = optional_vec(r.validation_z);
      }
    steps.push_back(e);
  }
  return steps;
}
}  // namespace

json fit_to_json(const FitReport& report, const SessionData& session) {
  const ParamVector theta = report.params.to_vector();
  json j = params_block(theta);
  j["sensitivity_matrix"] = mat(report.sensitivity);
  j["correction_matrix"] = mat(report.correction);
  j["std"] = params_block(report.std);
  j["ci95"] = params_block(report.ci95);
  j["ci95_dof"] = params_block(report.interval_dof);
  json cov = json::array();
  for (int r = 0; r < kParamCount; ++r) {
    json row = json::array();
    for (int c = 0; c < kParamCount; ++c) row.push_back(report.covariance(r, c));
    cov.push_back(row);
  }
  j["covariance"] = cov;
  j["residual"] = {{"rms_dps", report.rms_dps},
                   {"sigma_dps", report.sigma_dps},
                   {"chi2", report.chi2},
                   {"dof", report.dof},
                   {"p_value", optional_number(report.p_value)},
                   {"covariance_scale", 1.0},
                   {"placement_std_deg", report.placement.std_deg},
                   {"placement_std_deg_std", optional_number(report.placement.std_std_deg)},
                   {"placement_estimated", report.placement.estimated},
                   {"placement_prior_deg", report.placement.prior_deg}};
  j["loo_rms_dps"] = optional_number(report.loo_rms_dps);
  j["validation_rms_dps"] = optional_number(report.validation_rms_dps);
  j["suspect_steps"] = report.suspect_steps;
  j["temperature"] =
      report.temperature
          ? json{{"reference_c", report.temperature->reference_c},
                 {"bias_slope_dps_per_c", vec(report.temperature->slope_dps_per_c)},
                 {"bias_slope_std_dps_per_c", vec(report.temperature->slope_std_dps_per_c)}}
          : json(nullptr);
  j["trustworthy"] = report.verdict.status == VerdictStatus::kTrustworthy;
  j["verdict"] = verdict_json(report.verdict);
  j["method"] = to_string(report.method);
  j["loss"] = to_string(report.loss);
  j["message"] = report.message;
  j["plan"] = session.plan.name;
  j["source"] = session.source_spec;
  j["steps"] = steps_json(session, &report);
  j["error"] = nullptr;
  return j;
}

json failure_to_json(const Error& error, const SessionData* session) {
  // The same keys as a fit's document, so that the two can never drift apart.
  const FitReport no_fit;
  const SessionData no_session;
  json j = fit_to_json(no_fit, no_session);
  for (auto& [key, value] : j.items()) value = nullptr;
  j["suspect_steps"] = json::array();
  if (session) {
    j["plan"] = session->plan.name;
    j["source"] = session->source_spec;
    for (const StepRecord& r : session->steps)
      if (r.status == StepStatus::kFailed) j["suspect_steps"].push_back(r.id);
  }
  j["steps"] = session ? steps_json(*session, nullptr) : json::array();
  j["error"] = error_to_json(error)["error"];
  return j;
}

Result<ExportedFit> fit_from_json(const json& j) {
  if (!j.is_object() || !j.contains("gain"))
    return bad_input("the session has no fit yet: run `gyrocal fit --session DIR` first");
  ExportedFit out;
  out.json = j;
  try {
    auto read = [](const json& block) {
      ParamVector theta;
      for (int i = 0; i < 3; ++i) theta[i] = block.at("gain").at(i).get<double>();
      for (int i = 0; i < 6; ++i)
        theta[3 + i] = block.at("alpha_rad").at(std::string(kAlphaNames[i])).get<double>();
      for (int i = 0; i < 3; ++i) theta[9 + i] = block.at("bias_dps").at(i).get<double>();
      return theta;
    };
    out.params = CalibrationParams::from_vector(read(j));
    out.std = read(j.at("std"));
    if (j.contains("temperature") && !j["temperature"].is_null()) {
      const json& t = j["temperature"];
      TemperatureBias tb;
      tb.reference_c = t.at("reference_c").get<double>();
      for (int i = 0; i < 3; ++i) {
        tb.slope_dps_per_c[i] = t.at("bias_slope_dps_per_c").at(i).get<double>();
        tb.slope_std_dps_per_c[i] = t.at("bias_slope_std_dps_per_c").at(i).get<double>();
      }
      out.temperature = tb;
    }
  } catch (const json::exception& e) {
    return bad_input(std::string("damaged fit in the session: ") + e.what());
  }
  return out;
}

}  // namespace gyrocal
