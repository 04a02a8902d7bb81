#include "io/session/fit_record.hpp"

#include <cmath>
#include <stdexcept>

#include "core/base/text.hpp"
#include "io/formats/json_eigen.hpp"
#include "io/formats/json_text.hpp"
#include "io/session/sensor_inputs.hpp"
#include "io/session/sensor_record.hpp"

namespace gyrocal {

using nlohmann::json;

namespace {
const auto& vec = json_vec3;
const auto& mat = json_mat3;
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

json names_of(const std::vector<int>& parameters) {
  json names = json::array();
  for (const int k : parameters) names.push_back(kParamNames.at(static_cast<size_t>(k)));
  return names;
}

json precision_json(const GroupPrecision& p) {
  return {{"std", p.worst_std},
          {"worst", kParamNames.at(static_cast<size_t>(p.worst))},
          {"tolerance", p.tolerance},
          {"ok", p.ok},
          {"accepted_weak", p.accepted_weak},
          {"beyond", names_of(p.beyond)},
          {"fix", p.fix}};
}

json verdict_json(const Verdict& v) {
  json precision = json::object();
  for (const GroupPrecision& p : v.precision) precision[to_string(p.group)] = precision_json(p);
  return {{"status", to_string(v.status)}, {"accepted", v.accepted}, {"consistent", v.consistent},
          {"precise", v.precise},          {"precision", precision}, {"reasons", v.reasons},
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
        // A rotating step's static window, fitted as a zero-rate observation, has its own.
        json& into = r.static_window ? e["static_window_fit"] : e;
        into["residual_dps"] = vec(r.residual_dps);
        into["sigma_dps"] = vec(r.sigma_dps);
        into["chi2"] = r.chi2;
        into["loo_residual_dps"] = optional_vec(r.loo_residual_dps);
        into["loo_z"] = optional_vec(r.loo_z);
        if (!r.static_window) into["validation_z"] = optional_vec(r.validation_z);
        if (r.pose_error_deg) {
          into["pose_error_deg"] = *r.pose_error_deg;
          into["pose_error_std_deg"] = r.pose_error_std_deg.value_or(0);
        }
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
  j["std"] = params_block(report.std_error);
  j["ci95"] = params_block(report.ci95);
  j["ci95_dof"] = params_block(report.interval_dof);
  json cov = json::array();
  for (int r = 0; r < kParamCount; ++r) {
    json row = json::array();
    for (int c = 0; c < kParamCount; ++c) row.push_back(report.covariance(r, c));
    cov.push_back(row);
  }
  j["covariance"] = cov;
  j["residual"] = {
      {"rms_dps", report.rms_dps},
      {"sigma_dps", report.sigma_dps},
      {"chi2", report.chi2},
      {"dof", report.dof},
      {"p_value", optional_number(report.p_value)},
      {"covariance_scale", 1.0},
      {"placement_std_deg", report.placement.std_deg},
      {"placement_std_deg_std", optional_number(report.placement.std_std_deg)},
      {"placement_estimated", report.placement.estimated},
      {"placement_prior_deg", report.placement.prior_deg},
      {"placement_note", report.placement.note},
      {"bias_drift",
       {{"modelled", report.bias_drift.modelled},
        {"estimated", report.bias_drift.estimated},
        {"rw_dps_per_sqrt_s", report.bias_drift.rw_dps_per_sqrt_s},
        {"rw_std_dps_per_sqrt_s", optional_number(report.bias_drift.rw_std_dps_per_sqrt_s)},
        {"note", report.bias_drift.note}}}};
  j["loo_rms_dps"] = optional_number(report.loo_rms_dps);
  j["validation_rms_dps"] = optional_number(report.validation_rms_dps);
  j["suspect_steps"] = report.suspect_steps;
  j["temperature"] =
      report.temperature
          ? json{{"reference_c", report.temperature->reference_c},
                 {"bias_slope_dps_per_c", vec(report.temperature->slope_dps_per_c)},
                 {"bias_slope_std_dps_per_c", vec(report.temperature->slope_std_dps_per_c)}}
          : json(nullptr);
  // The accelerometer and the magnetometer from the same session's steps, beside the gyro.
  const SensorInputs sensors = sensor_inputs(session);
  add_sensor_fits(j, calibrate_accelerometer(sensors, session.plan),
                  calibrate_magnetometer(sensors, session.plan));
  add_g_sensitivity(j, estimate_g_sensitivity(sensors));
  j["trustworthy"] = report.verdict.status == VerdictStatus::kTrustworthy;
  j["verdict"] = verdict_json(report.verdict);
  j["method"] = to_string(report.method);
  j["loss"] = to_string(report.loss);
  j["termination"] = to_string(report.termination);
  j["evaluations"] = report.evaluations;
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

namespace {

// A stored fit is read field by field, straight through: the first field that is missing or of
// the wrong kind is kept, named by its path ("fit.std_error.gain[1]"), and every read after it
// gives a neutral value (null, 0, false, ""), so that the caller checks once, at the end.
struct FieldProblem {
  std::optional<std::string> first;
  void note(std::string problem) {
    if (!first) first = std::move(problem);
  }
};

const json& null_json() {
  static const json null;
  return null;
}

// A node of the stored fit with its path, so that every problem names the field it is about.
struct Node {
  const json& j;
  std::string path;
  FieldProblem* problem;

  Node operator[](const char* key) const {
    if (!j.is_object() || !j.contains(key)) return missing(path + "." + key + " is missing", key);
    return {j[key], path + "." + key, problem};
  }
  Node at(size_t i) const {
    if (!j.is_array() || i >= j.size())
      return missing(path + strf(" must be a list of at least %zu entries", i + 1), "");
    return {j[i], strf("%s[%zu]", path.c_str(), i), problem};
  }
  bool is_null() const { return j.is_null(); }
  bool has(const char* key) const { return j.is_object() && j.contains(key); }
  double number() const {
    if (!j.is_number()) return wrong(" must be a number", 0.0);
    return j.get<double>();
  }
  int whole() const {
    if (!j.is_number_integer() || j.get<int64_t>() < INT32_MIN || j.get<int64_t>() > INT32_MAX)
      return wrong(" must be a whole number", 0);
    return static_cast<int>(j.get<int64_t>());
  }
  bool flag() const {
    if (!j.is_boolean()) return wrong(" must be true or false", false);
    return j.get<bool>();
  }
  std::string text() const {
    if (!j.is_string()) return wrong(" must be a string", std::string());
    return j.get<std::string>();
  }
  // The length of a list; `what` names its entries in the problem when it is not one.
  size_t list_size(const char* what) const {
    if (!j.is_array()) return wrong(std::string(" must be a list") + what, size_t{0});
    return j.size();
  }
  std::vector<std::string> texts() const {
    std::vector<std::string> out;
    for (size_t i = 0, n = list_size(" of strings"); i < n; ++i) out.push_back(at(i).text());
    return out;
  }
  std::optional<double> optional_number() const {
    if (is_null()) return std::nullopt;
    return number();
  }
  Eigen::Vector3d vec() const { return {at(0).number(), at(1).number(), at(2).number()}; }
  std::optional<Eigen::Vector3d> optional_vec() const {
    if (is_null()) return std::nullopt;
    return vec();
  }
  // One of `values` by its to_string; the first of them where it is none.
  template <class Enum, size_t N>
  Enum one_of(const std::array<Enum, N>& values) const {
    const std::string t = text();
    for (const Enum v : values)
      if (t == to_string(v)) return v;
    std::string list;
    for (const Enum v : values) list += std::string(list.empty() ? "" : ", ") + to_string(v);
    return wrong(" '" + t + "' is not one of " + list, values[0]);
  }
  void fail(const std::string& what) const { problem->note(path + what); }

 private:
  Node missing(std::string what, const char* key) const {
    problem->note(std::move(what));
    return {null_json(), path + (*key ? "." : "") + key, problem};
  }
  template <class T>
  T wrong(const std::string& what, T neutral) const {
    fail(what);
    return neutral;
  }
};

int parameter_named(const Node& n) {
  const std::string name = n.text();
  for (size_t k = 0; k < kParamNames.size(); ++k)
    if (name == kParamNames[k]) return static_cast<int>(k);
  n.fail(" '" + name + "' is not a parameter's name");
  return 0;
}

ParamVector params_from(const Node& block) {
  ParamVector theta;
  for (size_t i = 0; i < 3; ++i) theta[static_cast<int>(i)] = block["gain"].at(i).number();
  for (size_t i = 0; i < 6; ++i)
    theta[3 + static_cast<int>(i)] =
        block["alpha_rad"][std::string(kAlphaNames[i]).c_str()].number();
  for (size_t i = 0; i < 3; ++i) theta[9 + static_cast<int>(i)] = block["bias_dps"].at(i).number();
  return theta;
}

GroupPrecision precision_from(const Node& n, ParamBlock group) {
  GroupPrecision p;
  p.group = group;
  p.worst_std = n["std"].number();
  p.worst = parameter_named(n["worst"]);
  p.tolerance = n["tolerance"].number();
  p.ok = n["ok"].flag();
  p.accepted_weak = n["accepted_weak"].flag();
  const Node beyond = n["beyond"];
  for (size_t i = 0, count = beyond.list_size(" of strings"); i < count; ++i)
    p.beyond.push_back(parameter_named(beyond.at(i)));
  p.fix = n["fix"].text();
  return p;
}

Verdict verdict_from(const Node& n) {
  Verdict v;
  v.status = n["status"].one_of(std::array{
      VerdictStatus::kTrustworthy, VerdictStatus::kNotTrustworthy, VerdictStatus::kNotChecked});
  v.accepted = n["accepted"].flag();
  v.consistent = n["consistent"].flag();
  v.precise = n["precise"].flag();
  for (size_t g = 0; g < kParamBlocks.size(); ++g)
    v.precision.at(g) = precision_from(n["precision"][to_string(kParamBlocks[g])], kParamBlocks[g]);
  v.reasons = n["reasons"].texts();
  v.warnings = n["warnings"].texts();
  return v;
}

// The fit's residual block: goodness of fit and the placement error it used.
void residual_from(const Node& n, FitReport& r) {
  r.rms_dps = n["rms_dps"].number();
  r.sigma_dps = n["sigma_dps"].number();
  r.chi2 = n["chi2"].number();
  r.dof = n["dof"].whole();
  r.p_value = n["p_value"].optional_number();
  r.placement.std_deg = n["placement_std_deg"].number();
  r.placement.std_std_deg = n["placement_std_deg_std"].optional_number();
  r.placement.estimated = n["placement_estimated"].flag();
  r.placement.prior_deg = n["placement_prior_deg"].number();
  r.placement.note = n["placement_note"].text();
  // Fits stored before the bias's wander was modelled have no such block: they held it constant.
  if (n.has("bias_drift")) {
    const Node d = n["bias_drift"];
    r.bias_drift.modelled = d["modelled"].flag();
    r.bias_drift.estimated = d["estimated"].flag();
    r.bias_drift.rw_dps_per_sqrt_s = d["rw_dps_per_sqrt_s"].number();
    r.bias_drift.rw_std_dps_per_sqrt_s = d["rw_std_dps_per_sqrt_s"].optional_number();
    r.bias_drift.note = d["note"].text();
  } else {
    r.bias_drift.note = "fitted with the bias held constant";
  }
}

// The fitted and validated steps' residuals (a step without `residual_dps` was not fitted).
std::vector<StepResidual> step_residuals_from(const Node& steps) {
  std::vector<StepResidual> out;
  for (size_t i = 0, count = steps.list_size(""); i < count; ++i) {
    const Node s = steps.at(i);
    if (!s.j.is_object()) continue;
    if (s.j.contains("static_window_fit")) {
      const Node w = s["static_window_fit"];
      StepResidual r;
      r.step_id = s["id"].text();
      r.role = StepRole::kStatic;
      r.static_window = true;
      r.residual_dps = w["residual_dps"].vec();
      r.sigma_dps = w["sigma_dps"].vec();
      r.chi2 = w["chi2"].number();
      r.loo_residual_dps = w["loo_residual_dps"].optional_vec();
      r.loo_z = w["loo_z"].optional_vec();
      out.push_back(r);
    }
    if (!s.j.contains("residual_dps")) continue;
    StepResidual r;
    r.step_id = s["id"].text();
    const std::string role = s["role"].text();
    const auto parsed = parse_step_role(role);
    if (!parsed) s["role"].fail(" '" + role + "' is not a step role");
    r.role = parsed.value_or(StepRole::kCalibrate);
    r.residual_dps = s["residual_dps"].vec();
    r.sigma_dps = s["sigma_dps"].vec();
    r.chi2 = s["chi2"].number();
    r.loo_residual_dps = s["loo_residual_dps"].optional_vec();
    r.loo_z = s["loo_z"].optional_vec();
    r.validation_z = s["validation_z"].optional_vec();
    if (s.has("pose_error_deg")) {
      r.pose_error_deg = s["pose_error_deg"].number();
      r.pose_error_std_deg = s["pose_error_std_deg"].number();
    }
    out.push_back(r);
  }
  return out;
}

FitReport report_from(const Node& n) {
  FitReport r;
  r.params = CalibrationParams::from_vector(params_from(n));
  r.sensitivity = sensitivity_matrix(r.params);
  r.correction = correction_matrix(r.params);
  // What gyrocal writes always inverts: gains that are not zero, angles a long way from 1 rad.
  if (!r.sensitivity.allFinite() || !r.correction.allFinite() ||
      !(r.params.gain.cwiseAbs().minCoeff() > 0))
    n.fail(": the gains and angles do not make an invertible model");
  r.std_error = params_from(n["std"]);
  r.ci95 = params_from(n["ci95"]);
  r.interval_dof = params_from(n["ci95_dof"]);
  for (size_t row = 0; row < kParamCount; ++row)
    for (size_t col = 0; col < kParamCount; ++col)
      r.covariance(static_cast<int>(row), static_cast<int>(col)) =
          n["covariance"].at(row).at(col).number();
  residual_from(n["residual"], r);
  r.loo_rms_dps = n["loo_rms_dps"].optional_number();
  r.validation_rms_dps = n["validation_rms_dps"].optional_number();
  r.suspect_steps = n["suspect_steps"].texts();
  if (const Node t = n["temperature"]; !t.is_null())
    r.temperature = TemperatureBias{t["reference_c"].number(), t["bias_slope_dps_per_c"].vec(),
                                    t["bias_slope_std_dps_per_c"].vec()};
  r.verdict = verdict_from(n["verdict"]);
  r.method = n["method"].one_of(std::array{FitMethod::kLinear, FitMethod::kNlopt});
  r.loss = n["loss"].one_of(std::array{FitLoss::kL2, FitLoss::kHuber});
  r.termination = n["termination"].one_of(std::array{
      FitTermination::kConverged, FitTermination::kMaxEvaluations, FitTermination::kFailure});
  r.evaluations = n["evaluations"].whole();
  r.message = n["message"].text();
  r.steps = step_residuals_from(n["steps"]);
  return r;
}

}  // namespace

Result<FitReport> stored_fit(const SessionStore& store) {
  const SessionData& d = store.data();
  if (d.fit) return *d.fit;
  const std::string fix = "`gyrocal fit --session " + store.dir() + "` fits its steps";
  if (!d.fit_problem.empty())
    return bad_input("session " + store.dir() + ": " + d.fit_problem + ": " + fix + " again");
  return bad_input("session " + store.dir() + " has no fit yet: " + fix);
}

Result<FitReport> fit_from_json(const json& j) {
  FieldProblem problem;
  FitReport report = report_from(Node{j, "fit", &problem});
  if (problem.first) return bad_input(*problem.first);
  return report;
}

}  // namespace gyrocal
