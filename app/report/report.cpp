#include "app/report/report.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "app/procedure/history_changes.hpp"
#include "app/procedure/noise_analysis.hpp"
#include "app/procedure/plan_advice.hpp"
#include "app/procedure/procedure.hpp"
#include "app/procedure/text_report.hpp"
#include "app/report/report_plots.hpp"
#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/model/geometry.hpp"
#include "io/formats/csv_reader.hpp"
#include "io/report/gnuplot.hpp"
#include "io/session/fit_record.hpp"
#include "io/session/sensor_inputs.hpp"
#include "io/sources/replay_source.hpp"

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
Result<StepSignal> read_step_signal(const std::string& path, const StepRecord& record,
                                    const CsvReadOptions& options) {
  const CaptureSummary& capture = record.capture;
  auto reader = CsvSampleReader::open(path, options);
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

std::string status_cell(const CheckResult& check) {
  const std::string status = to_string(check.status);
  return fmt::format("<td class=\"text {}\">{}</td>",
                     check.status == CheckStatus::kNotApplicable ? "" : status, escape(status));
}

// What every section reads: the session, its stored fit, and the list of what could not be
// drawn.
struct ReportContext {
  const SessionStore& store;
  const SessionData& d;
  const FitReport& fit;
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
      escape(c.store.dir()), escape(d.source_spec), escape(device_text(d.device)),
      escape(d.plan.name), d.plan.steps.size(), d.plan.turntable.rpm,
      to_string(d.plan.turntable.direction), escape(d.created_at), escape(d.updated_at),
      utc_now_iso8601(), GYROCAL_VERSION);
  return h;
}

// The verdict, each group's precision, and the verdict's reasons and warnings.
std::string verdict_section(const ReportContext& c) {
  const Verdict& v = c.fit.verdict;
  const std::string status = to_string(v.status);
  std::string h =
      fmt::format("<h2>Verdict</h2>\n<p class=\"verdict {}\" id=\"verdict\">{}{}</p>\n",
                  escape(status), escape(status), v.accepted ? " (accepted)" : " (not accepted)");
  h += "<table id=\"precision\"><tr><th class=\"text\">group</th><th>worst std</th>"
       "<th>tolerance</th><th class=\"text\">precision</th></tr>\n";
  for (const GroupPrecision& p : v.precision)
    h += fmt::format(
        "<tr data-group=\"{}\"><td class=\"text\">{}</td><td>{:.3g}</td><td>{:.3g}</td>"
        "<td class=\"text {}\">{}</td></tr>\n",
        to_string(p.group), plural_name(p.group), p.worst_std, p.tolerance,
        p.ok              ? "pass"
        : p.accepted_weak ? "warn"
                          : "fail",
        p.ok              ? "ok"
        : p.accepted_weak ? "weak, accepted"
                          : "beyond tolerance");
  h += "</table>\n";
  for (const auto& [name, list] : {std::pair{"reasons", &v.reasons}, {"warnings", &v.warnings}})
    if (!list->empty()) {
      h += fmt::format("<p>{}:</p><ul>\n", name);
      for (const std::string& r : *list) h += "<li>" + escape(r) + "</li>\n";
      h += "</ul>\n";
    }
  return h;
}

// "none" for a figure the fit does not have, else the figure.
std::string optional_dps(const std::optional<double>& value) {
  return value ? fmt::format("{:.4g} °/s", *value) : "none";
}

// The parameters, from the stored fit, and the residuals' summary.
std::string parameters_section(const ReportContext& c) {
  const FitReport& fit = c.fit;
  std::string h =
      "<h2>Parameters</h2>\n<table id=\"parameters\">\n<tr><th "
      "class=\"text\">parameter</th><th>value</th>"
      "<th>standard error</th><th>95 % interval</th></tr>\n";
  const ParamVector value = fit.params.to_vector();
  for (int k = 0; k < kParamCount; ++k) {
    static constexpr const char* kBlockNames[] = {"gain", "alpha_rad", "bias_dps"};
    const int in_block = k - block_first(param_block(k));
    const std::string name = fmt::format("{} {}", kBlockNames[static_cast<int>(param_block(k))],
                                         param_block(k) == ParamBlock::kAlpha
                                             ? kAlphaNames.at(static_cast<size_t>(in_block))
                                             : std::string_view(kAxisNames[in_block]));
    const double v = value[k], i = fit.ci95[k];
    h += fmt::format(
        "<tr data-param=\"{}\"><td class=\"text\">{}</td>{}{}<td>[{:.6g}, {:.6g}]</td></tr>\n",
        escape(name), escape(name), cell(v), cell(fit.std_error[k], "{:.3g}"), v - i, v + i);
  }
  h += "</table>\n";
  h += fmt::format(
      "<p>RMS residual {:.4g} °/s; χ² {:.4g} on {} degrees of freedom, p-value {}; placement error "
      "{:.3g}° "
      "({}); {}; leave-one-out RMS {}; validation RMS {}.</p>\n",
      fit.rms_dps, fit.chi2, fit.dof, fit.p_value ? fmt::format("{:.3g}", *fit.p_value) : "none",
      fit.placement.std_deg, fit.placement.estimated ? "estimated" : "the plan's prior",
      escape(bias_drift_text(fit.bias_drift)), optional_dps(fit.loo_rms_dps),
      optional_dps(fit.validation_rms_dps));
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
          kParamNames[static_cast<size_t>(k)], predicted->std_error[k], c.fit.std_error[k],
          parameter_tolerance(c.d.plan, k));
    h += "</table>\n";
  } else {
    h += "<p>" + escape(predicted.error().message) + "</p>\n";
  }
  return h;
}

// A fitted step as the fit plots draw it.
StepPoint step_point(const SessionData& d, const StepResidual& r) {
  const Step* step = d.plan.find_step(r.step_id);
  const StepRecord* record = nullptr;
  for (const StepRecord& s : d.steps)
    if (s.id == r.step_id) record = &s;
  if (!step || !record) return {};
  return StepPoint{r.step_id, record->capture.mean_dps,
                   record->reference.rate_about_up_dps * up_axis(*step), r.residual_dps,
                   r.sigma_dps};
}

// Every step with its checks, and the checks' reasons.
std::string steps_section(const ReportContext& c) {
  std::string h =
      "<h2>Steps</h2>\n<table id=\"steps\"><tr><th class=\"text\">step</th><th "
      "class=\"text\">role</th><th class=\"text\">"
      "status</th><th>samples</th><th>mean (°/s)</th><th>reference rpm</th><th "
      "class=\"text\">rpm</th><th class=\"text\">"
      "oscillation</th><th class=\"text\">resolution</th><th class=\"text\">pose</th></tr>\n";
  for (size_t i = 0; i < c.d.steps.size(); ++i) {
    const StepRecord& s = c.d.steps[i];
    h += fmt::format(
        "<tr data-step=\"{}\"><td class=\"text\">{}</td><td class=\"text\">{}</td><td "
        "class=\"text\">{}</td>",
        escape(s.id), escape(s.id), to_string(c.d.plan.steps.at(i).role), to_string(s.status));
    if (s.status != StepStatus::kPending) {
      const Eigen::Vector3d& m = s.capture.mean_dps;
      h += fmt::format("<td>{}</td><td>{:.4f} {:.4f} {:.4f}</td><td>{:.4f} ({})</td>", s.capture.n,
                       m.x(), m.y(), m.z(), s.reference.rpm(), to_string(s.reference.source));
      const StepChecks checks = s.checks.value_or(StepChecks{});
      for (const CheckResult* check :
           {&checks.rpm, &checks.oscillation, &checks.resolution, &checks.pose})
        h += status_cell(*check);
    }
    h += "</tr>\n";
  }
  h += "</table>\n<details><summary>the checks' reasons</summary><ul>\n";
  for (const StepRecord& s : c.d.steps)
    if (s.checks)
      for (const auto& [name, check] : {std::pair{"rpm", &s.checks->rpm},
                                        {"oscillation", &s.checks->oscillation},
                                        {"resolution", &s.checks->resolution},
                                        {"pose", &s.checks->pose}})
        h += fmt::format("<li>{} {}: {}</li>\n", escape(s.id), name, escape(check->reason));
  h += "</ul></details>\n";
  // What the source said of each step: where in one recording it was found, a line cut short.
  std::string notes;
  for (const StepRecord& s : c.d.steps)
    for (const std::string& note : s.source_notes)
      notes += fmt::format("<li>{}: {}</li>\n", escape(s.id), escape(note));
  if (!notes.empty())
    h += "<details open id=\"source-notes\"><summary>where the samples came from</summary><ul>\n" +
         notes + "</ul></details>\n";
  return h;
}

std::string fit_section(const ReportContext& c) {
  std::vector<StepPoint> points;
  for (const StepResidual& r : c.fit.steps)
    if (!r.static_window) points.push_back(step_point(c.d, r));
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
    auto signal = read_step_signal(c.store.path_of(r.raw_file), r,
                                   ReplaySource::read_options_for(c.store.data().source_spec));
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

// The accelerometer and the magnetometer, calibrated from the same steps: their verdicts, and
// each pose's gravity and each circle's field before and after.
std::string sensors_section(const ReportContext& c) {
  const SensorInputs in = sensor_inputs(c.d);
  if (!in.has_accel && !in.has_mag) return "";
  std::string h = "<h2>Accelerometer and magnetometer</h2>\n<ul>\n";
  for (const std::string& line : sensor_lines(c.d)) h += "<li>" + escape(line) + "</li>\n";
  h += "</ul>\n";
  const AccelResult accel = calibrate_accelerometer(in, c.d.plan);
  if (accel.fit) {
    std::vector<GravityPoint> poses;
    for (const AccelPose& p : in.poses) {
      // |a|'s standard error: each axis's along the pose's direction.
      const Eigen::Vector3d along = p.mean_g.normalized();
      const double sigma = along.cwiseProduct(p.sem_g).norm();
      poses.push_back(
          {p.id, p.mean_g.norm(), accel_calibrated(*accel.fit, p.mean_g, p.temp_c).norm(), sigma});
    }
    h += figure(gravity_script(poses, c.d.plan.turntable.gravity_g()),
                "accelerometer: each pose's static window, raw and calibrated, against gravity",
                c.problems);
  }
  const MagResult mag = calibrate_magnetometer(in, c.d.plan);
  if (mag.fit) {
    std::vector<FieldTrace> traces;
    for (const MagCircle& circle : in.circles) {
      FieldTrace t{circle.id, {}, {}};
      for (const Eigen::Vector3d& m : circle.readings) {
        t.raw.push_back(m.norm());
        t.calibrated.push_back(mag_calibrated(mag.fit->calibration, m).norm());
      }
      traces.push_back(std::move(t));
    }
    h += figure(field_script(traces, mag.fit->calibration.field_norm),
                "magnetometer: the field's magnitude at every kept reading, raw and calibrated",
                c.problems);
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
    if (!n.accel) continue;
    h += figure(allan_script("step " + n.step_id +
                                 ": the accelerometer's overlapping Allan deviation, 68 % band",
                             n.accel->axes, "g"),
                "step " + n.step_id + ": the accelerometer's Allan deviation", c.problems);
    h += "<ul>\n";
    for (const std::string& line : noise_summary_lines(*n.accel))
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
  if (!c.fit.temperature && temps.empty()) return "";
  std::optional<std::pair<double, double>> range;
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();
  double reference = 0;
  if (c.fit.temperature && hi > lo) {
    range = std::make_pair(lo, hi);
    slope = c.fit.temperature->slope_dps_per_c;
    reference = c.fit.temperature->reference_c;
  }
  return "<h2>Bias and temperature</h2>\n" +
         figure(temperature_script(temps, range, reference, c.fit.params.bias_dps, slope),
                "bias against temperature", c.problems);
}

// The device's calibrations: a table of them, the latest one's changes since the one before,
// and each group of parameters against the date with its 95 % interval.
std::string history_section(const ReportContext& c, const ReportHistory& history) {
  if (history.device.empty()) return "";
  std::string h = "<h2 id=\"history\">History of " + escape(history.device) + "</h2>\n";
  if (history.entries.empty())
    return h + "<p>" +
           escape(history.note.empty() ? "no calibration of this device recorded yet"
                                       : history.note) +
           "</p>\n";
  h += "<table><tr><th>#</th><th>date (UTC)</th><th>kind</th><th>session</th>"
       "<th>trustworthy</th></tr>\n";
  for (const HistoryEntry& e : history.entries)
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", e.id,
                     escape(e.at_utc), escape(e.kind + (e.format.empty() ? "" : " " + e.format)),
                     escape(e.session),
                     escape(e.sensors_trusted.empty() ? "none" : joined(e.sensors_trusted)));
  h += "</table>\n";
  if (history.entries.size() >= 2) {
    const HistoryEntry &before = history.entries[history.entries.size() - 2],
                       &now = history.entries.back();
    const CalibrationChanges changes = changes_between(before, now);
    h += fmt::format(
        "<p>#{} since #{} ({}): {} of {} parameters moved, a change beyond {:.2f} of its "
        "standard error (5 % for all at once).</p>\n<table><tr><th>sensor</th><th>parameter</th>"
        "<th>change</th><th>±σ</th><th></th></tr>\n",
        now.id, before.id, escape(before.at_utc), changes.moved_count(), changes.parameters.size(),
        changes.threshold_z);
    for (const ChangedParameter& p : changes.parameters)
      h += fmt::format(
          "<tr><td>{}</td><td>{}</td><td>{:+.3g} {}</td><td>{:.2g}</td><td{}>{}</td></tr>\n",
          escape(p.sensor), escape(p.name), p.change.delta, escape(p.unit), p.change.std,
          p.change.moved ? " class=\"fail\"" : "", p.change.moved ? "moved" : "unchanged");
    h += "</table>\n";
  }
  // One plot a group: a sensor's parameters of one kind (its gains, its angles, ...), in the
  // order the calibrations first hold them; each parameter a series.
  struct Group {
    std::string sensor, kind, unit;
    std::vector<HistorySeries> series;
  };
  std::vector<Group> groups;
  for (const HistoryEntry& e : history.entries)
    for (const HistoryParameter& p : e.parameters) {
      const std::string kind = p.name.substr(0, p.name.rfind(' '));
      auto g = std::find_if(groups.begin(), groups.end(),
                            [&](const Group& g) { return g.sensor == p.sensor && g.kind == kind; });
      if (g == groups.end()) g = groups.insert(groups.end(), Group{p.sensor, kind, p.unit, {}});
      auto it = std::find_if(g->series.begin(), g->series.end(),
                             [&](const HistorySeries& s) { return s.name == p.name; });
      if (it == g->series.end())
        it = g->series.insert(g->series.end(), HistorySeries{p.name, {}, {}, {}});
      it->at_utc.push_back(e.at_utc);
      it->value.push_back(p.value);
      it->half_width_95.push_back(1.96 * p.std);
    }
  for (const Group& g : groups)
    h += figure(history_script(g.sensor + " " + g.kind + " by calibration, 95 % intervals",
                               g.unit.empty() ? "(no unit)" : g.unit, g.series),
                "history: " + g.sensor + " " + g.kind, c.problems);
  return h;
}

std::string problems_section(const std::vector<std::string>& problems) {
  if (problems.empty()) return "";
  std::string h = "<h2>Problems making this report</h2>\n<ul>\n";
  for (const std::string& p : problems) h += "<li class=\"fail\">" + escape(p) + "</li>\n";
  return h + "</ul>\n";
}

}  // namespace

Result<ReportDocument> report_html(const SessionStore& store, const ReportHistory& history) {
  auto fit = stored_fit(store);
  if (!fit) return Error{fit.error().code, "report: " + fit.error().message};
  std::vector<std::string> problems;
  const ReportContext c{store, store.data(), *fit, problems};
  std::string h = head_section(c);
  h += verdict_section(c);
  h += parameters_section(c);
  h += uncertainty_section(c);
  h += steps_section(c);
  h += fit_section(c);
  h += sensors_section(c);
  h += signals_section(c);
  h += noise_section(c);
  h += temperature_section(c);
  h += history_section(c, history);
  h += problems_section(problems);
  h += "</body></html>\n";
  return ReportDocument{std::move(h), std::move(problems)};
}

}  // namespace gyrocal
