#include "app/report/report.hpp"

#include <fmt/format.h>

#include "app/procedure/noise_analysis.hpp"
#include "app/procedure/plan_advice.hpp"
#include "app/procedure/procedure.hpp"
#include "app/report/report_plots.hpp"
#include "core/base/units.hpp"
#include "core/model/geometry.hpp"
#include "io/export/fit_json.hpp"
#include "io/formats/csv_reader.hpp"
#include "io/report/gnuplot.hpp"

namespace gyrocal {

namespace {

using nlohmann::json;

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A number as it is printed, and exactly (17 digits) in a data attribute: the tests compare the
// attribute with the session's JSON.
std::string cell(double v, const char* format = "{:.6g}") {
  return fmt::format("<td data-value=\"{:.17g}\">{}</td>", v, fmt::format(fmt::runtime(format), v));
}

const char* kStyle = R"(<style>
body { font-family: sans-serif; margin: 2em auto; max-width: 1000px; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .6em 0; font-size: .92em; }
td, th { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
th { background: #f2f2f2; } td.text, th.text { text-align: left; }
.verdict { padding: .6em 1em; border-radius: 4px; font-weight: bold; }
.trustworthy { background: #e3f4e3; } .not_trustworthy { background: #fbe3e3; } .not_checked { background: #fdf3d7; }
.pass { color: #1e7b1e; } .warn { color: #a86b00; } .fail { color: #b3261e; font-weight: bold; }
figure { margin: 1em 0; } figcaption { font-size: .9em; color: #555; }
.plot svg { max-width: 100%; height: auto; }
</style>)";

// One figure; a plot gnuplot cannot draw is said in its place (the rest of the report stands).
std::string figure(const std::string& script, const std::string& caption,
                   std::vector<std::string>& problems) {
  auto svg = gnuplot_svg(script);
  if (!svg) {
    problems.push_back(caption + ": " + svg.error().message);
    return fmt::format("<p class=\"fail\">{}: {}</p>\n", escape(caption),
                       escape(svg.error().message));
  }
  return fmt::format("<figure><div class=\"plot\">{}</div><figcaption>{}</figcaption></figure>\n",
                     *svg, escape(caption));
}

// A step's raw samples read once: a spectrum of the whole capture and its trace in at most
// 1500 block means (memory flat in the capture's length).
struct StepSignal {
  std::optional<WelchSpectrum> spectrum;
  std::vector<double> t;
  std::array<std::vector<double>, 3> rate;
};
Result<StepSignal> read_step_signal(const std::string& path, const StepRecord& record) {
  const CaptureSummary& capture = record.capture;
  auto reader = CsvSampleReader::open(path);
  if (!reader) return reader.error();
  StepSignal out;
  if (capture.rate_hz > 0) out.spectrum.emplace(capture.rate_hz, capture.duration_s);
  const int64_t block = std::max<int64_t>(1, capture.n / 1500);
  std::vector<Sample> buffer(8192);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double t_sum = 0;
  int64_t in_block = 0;
  for (;;) {
    auto n = reader->read(buffer);
    if (!n) return n.error();
    if (*n == 0) break;
    for (size_t i = 0; i < *n; ++i) {
      if (out.spectrum) out.spectrum->add(buffer[i].gyro_dps);
      sum += buffer[i].gyro_dps;
      t_sum += buffer[i].t_s;
      if (++in_block < block) continue;
      out.t.push_back(t_sum / static_cast<double>(in_block));
      for (int a = 0; a < 3; ++a) out.rate[a].push_back(sum[a] / static_cast<double>(in_block));
      sum.setZero();
      t_sum = 0;
      in_block = 0;
    }
  }
  // Plots of other samples than the step's would mislead: a file changed since, not plotted.
  if (record.raw_xxh3 && reader->content_hash() != *record.raw_xxh3)
    return bad_input(raw_file_changed(record, reader->content_hash()) +
                     "; its spectrum and trace are not drawn: capture it again (run --redo " +
                     record.id + ")");
  return out;
}

Eigen::Vector3d vec3(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

std::string status_cell(const json& check) {
  const std::string status = check.value("status", "n/a");
  return fmt::format("<td class=\"text {}\">{}</td>",
                     status == "pass"   ? "pass"
                     : status == "warn" ? "warn"
                     : status == "fail" ? "fail"
                                        : "",
                     escape(status));
}

// What every section reads: the session, its stored fit (as JSON and typed), and the list
// of what could not be drawn.
struct ReportContext {
  const SessionStore& store;
  const SessionData& d;
  const json& fit;
  const ExportedFit& exported;
  std::vector<std::string>& problems;
};

std::string head_section(const ReportContext& c) {
  const SessionData& d = c.d;
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  h += fmt::format("<title>gyrocal report: {}</title>\n{}\n</head><body>\n", escape(c.store.dir()),
                   kStyle);
  h += fmt::format(
      "<h1>Gyroscope calibration report</h1>\n<table>\n"
      "<tr><th class=\"text\">session</th><td class=\"text\">{}</td></tr>\n"
      "<tr><th class=\"text\">source</th><td class=\"text\">{}</td></tr>\n"
      "<tr><th class=\"text\">device</th><td class=\"text\">{}</td></tr>\n"
      "<tr><th class=\"text\">plan</th><td class=\"text\">{} ({} steps; turntable {:.3f} rpm "
      "{})</td></tr>\n"
      "<tr><th class=\"text\">captured</th><td class=\"text\">{} to {}</td></tr>\n"
      "<tr><th class=\"text\">report made</th><td class=\"text\">{} by gyrocal "
      "{}</td></tr>\n</table>\n",
      escape(c.store.dir()), escape(d.source_spec), escape(d.device.dump()), escape(d.plan.name),
      d.plan.steps.size(), d.plan.turntable.rpm, to_string(d.plan.turntable.direction),
      escape(d.created_at), escape(d.updated_at), utc_now_iso8601(), GYROCAL_VERSION);
  return h;
}

// The verdict and its reasons.
std::string verdict_section(const ReportContext& c) {
  const json& verdict = c.fit.at("verdict");
  const std::string status = verdict.value("status", "");
  std::string h = fmt::format("<h2>Verdict</h2>\n<p class=\"verdict {}\" id=\"verdict\">{}{}</p>\n",
                              escape(status), escape(status),
                              verdict.value("accepted", false) ? " (accepted)" : " (not accepted)");
  for (const char* list : {"reasons", "warnings"})
    if (!verdict.at(list).empty()) {
      h += fmt::format("<p>{}:</p><ul>\n", list);
      for (const auto& r : verdict.at(list)) h += "<li>" + escape(r.get<std::string>()) + "</li>\n";
      h += "</ul>\n";
    }
  return h;
}

// "none" for a figure the fit does not have, else the figure.
std::string optional_dps(const json& value) {
  return value.is_null() ? "none" : fmt::format("{:.4g} °/s", value.get<double>());
}

// The parameters, from the stored fit, and the residuals' summary.
std::string parameters_section(const ReportContext& c) {
  const json& fit = c.fit;
  std::string h =
      "<h2>Parameters</h2>\n<table id=\"parameters\">\n<tr><th "
      "class=\"text\">parameter</th><th>value</th>"
      "<th>standard error</th><th>95 % interval</th></tr>\n";
  auto row = [&](const std::string& name, const json& value, const json& std, const json& ci) {
    const double v = value.get<double>(), s = std.get<double>(), i = ci.get<double>();
    h += fmt::format(
        "<tr data-param=\"{}\"><td class=\"text\">{}</td>{}{}<td>[{:.6g}, {:.6g}]</td></tr>\n",
        escape(name), escape(name), cell(v), cell(s, "{:.3g}"), v - i, v + i);
  };
  for (int i = 0; i < 3; ++i)
    row(fmt::format("gain {}", kAxisNames[i]), fit["gain"][i], fit["std"]["gain"][i],
        fit["ci95"]["gain"][i]);
  for (const auto& name : kAlphaNames) {
    const std::string n(name);
    row("alpha_rad " + n, fit["alpha_rad"][n], fit["std"]["alpha_rad"][n],
        fit["ci95"]["alpha_rad"][n]);
  }
  for (int i = 0; i < 3; ++i)
    row(fmt::format("bias_dps {}", kAxisNames[i]), fit["bias_dps"][i], fit["std"]["bias_dps"][i],
        fit["ci95"]["bias_dps"][i]);
  h += "</table>\n";
  const json& res = fit.at("residual");
  h += fmt::format(
      "<p>RMS residual {:.4g} °/s; χ² {:.4g} on {} degrees of freedom, p-value {}; placement error "
      "{:.3g}° "
      "({}); leave-one-out RMS {}; validation RMS {}.</p>\n",
      res.value("rms_dps", 0.0), res.value("chi2", 0.0), res.value("dof", 0),
      res["p_value"].is_null() ? "none" : fmt::format("{:.3g}", res["p_value"].get<double>()),
      res.value("placement_std_deg", 0.0),
      res.value("placement_estimated", false) ? "estimated" : "the plan's prior",
      optional_dps(fit["loo_rms_dps"]), optional_dps(fit["validation_rms_dps"]));
  return h;
}

// What the plan predicted, with the noise and placement measured here, against what was achieved.
std::string uncertainty_section(const ReportContext& c) {
  const AdvisorInputs inputs = advisor_inputs_from(c.d);
  auto predicted = predict_plan(c.d.plan, inputs.prediction);
  std::string h = "<h2>Predicted and achieved uncertainty</h2>\n";
  if (predicted) {
    h += fmt::format(
        "<p>The plan advisor's prediction with the noise ({:.3g} °/s/√Hz, {}) and placement "
        "({:.3g}°, {}) "
        "this session measured; condition number {:.3g}.</p>\n<table id=\"uncertainty\"><tr><th "
        "class=\"text\">"
        "parameter</th><th>predicted std</th><th>achieved std</th><th>tolerance</th></tr>\n",
        inputs.prediction.noise_density_dps_per_sqrt_hz, escape(inputs.noise_origin),
        inputs.prediction.placement_deg, escape(inputs.placement_origin),
        predicted->condition_number);
    for (int k = 0; k < kParamCount; ++k)
      h += fmt::format(
          "<tr><td class=\"text\">{}</td><td>{:.3g}</td><td>{:.3g}</td><td>{:.3g}</td></tr>\n",
          kParamNames[static_cast<size_t>(k)], predicted->std[k], c.exported.std[k],
          parameter_tolerance(c.d.plan, k));
    h += "</table>\n";
  } else {
    h += "<p>" + escape(predicted.error().message) + "</p>\n";
  }
  const auto warnings = achieved_warnings(c.d, c.exported.params, c.exported.std);
  if (!warnings.empty()) {
    h += "<ul>\n";
    for (const std::string& w : warnings) h += "<li class=\"warn\">" + escape(w) + "</li>\n";
    h += "</ul>\n";
  }
  return h;
}

// A fitted step as the fit plots draw it; nothing for a step without residuals.
std::optional<StepPoint> step_point(const SessionData& d, const json& s) {
  if (!s.contains("residual_dps") || s["residual_dps"].is_null()) return std::nullopt;
  const std::string id = s.value("id", "");
  const Step* step = d.plan.find_step(id);
  const StepRecord* record = nullptr;
  for (const StepRecord& r : d.steps)
    if (r.id == id) record = &r;
  if (!step || !record) return std::nullopt;
  return StepPoint{id, vec3(s["mean_dps"]), record->reference.rate_about_up_dps * up_axis(*step),
                   vec3(s["residual_dps"]), vec3(s["sigma_dps"])};
}

// Every step with its checks, and the checks' reasons.
std::string steps_section(const ReportContext& c) {
  std::string h =
      "<h2>Steps</h2>\n<table id=\"steps\"><tr><th class=\"text\">step</th><th "
      "class=\"text\">role</th><th class=\"text\">"
      "status</th><th>samples</th><th>mean (°/s)</th><th>reference rpm</th><th "
      "class=\"text\">rpm</th><th class=\"text\">"
      "oscillation</th><th class=\"text\">resolution</th><th class=\"text\">pose</th></tr>\n";
  for (const json& s : c.fit.at("steps")) {
    const std::string id = s.value("id", "");
    h += fmt::format(
        "<tr data-step=\"{}\"><td class=\"text\">{}</td><td class=\"text\">{}</td><td "
        "class=\"text\">{}</td>",
        escape(id), escape(id), escape(s.value("role", "")), escape(s.value("status", "")));
    if (s.contains("mean_dps")) {
      const Eigen::Vector3d m = vec3(s["mean_dps"]);
      h += fmt::format("<td>{}</td><td>{:.4f} {:.4f} {:.4f}</td><td>{:.4f} ({})</td>",
                       s.value("n", 0), m.x(), m.y(), m.z(), s.value("reference_rpm", 0.0),
                       escape(s.value("rpm_source", "")));
      const json checks = s.value("checks", json::object());
      for (const char* check : {"rpm", "oscillation", "resolution", "pose"})
        h += status_cell(checks.value(check, json::object()));
    }
    h += "</tr>\n";
  }
  h += "</table>\n<details><summary>the checks' reasons</summary><ul>\n";
  for (const json& s : c.fit.at("steps"))
    for (const char* check : {"rpm", "oscillation", "resolution", "pose"})
      if (s.contains("checks") && s["checks"].contains(check))
        h += fmt::format("<li>{} {}: {}</li>\n", escape(s.value("id", "")), check,
                         escape(s["checks"][check].value("reason", "")));
  h += "</ul></details>\n";
  return h;
}

std::string fit_section(const ReportContext& c) {
  std::vector<StepPoint> points;
  for (const json& s : c.fit.at("steps"))
    if (auto point = step_point(c.d, s)) points.push_back(*point);
  std::string h = "<h2>Fit</h2>\n";
  if (!points.empty()) {
    h += figure(measured_vs_expected_script(points),
                "measured − expected rate per step and axis, with the fitted model", c.problems);
    h += figure(residuals_script(points), "residuals per step with ±1σ error bars", c.problems);
  }
  return h;
}

// Each step's spectrum and trace, from its raw samples.
std::string signals_section(const ReportContext& c) {
  std::string h = "<h2>Each step's signal</h2>\n";
  for (const StepRecord& r : c.d.steps) {
    if (r.status == StepStatus::kPending || r.raw_file.empty()) continue;
    auto signal = read_step_signal(c.store.path_of(r.raw_file), r);
    if (!signal) {
      c.problems.push_back(signal.error().message);
      h += "<p class=\"fail\">" + escape(signal.error().message) + "</p>\n";
      continue;
    }
    if (signal->spectrum && signal->spectrum->segments() > 0) {
      const std::array<std::vector<double>, 3> asd = {
          signal->spectrum->asd(0), signal->spectrum->asd(1), signal->spectrum->asd(2)};
      h += figure(spectrum_script(r.id, signal->spectrum->frequencies_hz(), asd,
                                  r.checks ? r.checks->lines : std::vector<SpectralLine>{}),
                  "step " + r.id + ": spectrum, the lines found marked", c.problems);
    }
    h += figure(trace_script(r.id, signal->t, signal->rate, r.capture.mean_dps),
                "step " + r.id + ": rate trace", c.problems);
  }
  return h;
}

// The noise of the static steps.
std::string noise_section(const ReportContext& c) {
  auto noise = analyse_static_steps(c.store);
  if (!noise) {
    c.problems.push_back(noise.error().message);
    return "<p class=\"fail\">" + escape(noise.error().message) + "</p>\n";
  }
  if (noise->empty()) return "";
  std::string h = "<h2>Noise (static steps)</h2>\n";
  for (const StaticStepNoise& n : *noise) {
    h += figure(
        allan_script("step " + n.step_id + ": overlapping Allan deviation, 68 % band, fitted terms",
                     n.report.axes),
        "step " + n.step_id + ": Allan deviation", c.problems);
    h += "<ul>\n";
    for (const std::string& line : noise_summary_lines(n.report))
      h += "<li>" + escape(line) + "</li>\n";
    h += "</ul>\n";
  }
  return h;
}

// The bias against temperature: the static steps' means, and the fitted slope over the range
// the captures spanned.
std::string temperature_section(const ReportContext& c) {
  std::vector<TemperaturePoint> temps;
  double lo = 1e300, hi = -1e300;
  for (const StepRecord& r : c.d.steps) {
    if (r.status == StepStatus::kPending || !r.capture.temp_mean_c) continue;
    lo = std::min(lo, *r.capture.temp_mean_c);
    hi = std::max(hi, *r.capture.temp_mean_c);
    const Step* step = c.d.plan.find_step(r.id);
    if (step && step->role == StepRole::kStatic)
      temps.push_back({*r.capture.temp_mean_c, r.capture.mean_dps});
  }
  if (!c.exported.temperature && temps.empty()) return "";
  std::optional<std::pair<double, double>> range;
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();
  double reference = 0;
  if (c.exported.temperature && hi > lo) {
    range = std::make_pair(lo, hi);
    slope = c.exported.temperature->slope_dps_per_c;
    reference = c.exported.temperature->reference_c;
  }
  return "<h2>Bias and temperature</h2>\n" +
         figure(temperature_script(temps, range, reference, c.exported.params.bias_dps, slope),
                "bias against temperature", c.problems);
}

std::string problems_section(const std::vector<std::string>& problems) {
  if (problems.empty()) return "";
  std::string h = "<h2>Problems making this report</h2>\n<ul>\n";
  for (const std::string& p : problems) h += "<li class=\"fail\">" + escape(p) + "</li>\n";
  return h + "</ul>\n";
}

}  // namespace

Result<ReportDocument> report_html(const SessionStore& store) {
  auto exported = fit_from_json(store.data().fit);
  if (!exported) return Error{exported.error().code, "report: " + exported.error().message};
  std::vector<std::string> problems;
  const ReportContext c{store, store.data(), store.data().fit, *exported, problems};
  std::string h = head_section(c);
  h += verdict_section(c);
  h += parameters_section(c);
  h += uncertainty_section(c);
  h += steps_section(c);
  h += fit_section(c);
  h += signals_section(c);
  h += noise_section(c);
  h += temperature_section(c);
  h += problems_section(problems);
  h += "</body></html>\n";
  return ReportDocument{std::move(h), std::move(problems)};
}

}  // namespace gyrocal
