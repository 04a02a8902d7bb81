#include "io/export/noise_export.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/base/units.hpp"
#include "core/model/axis.hpp"

namespace gyrocal {

using nlohmann::json;

const std::vector<TermFigure>& term_figures(NoiseSensor sensor) {
  // The accelerometer's terms in its own unit, g: white noise as µg/√Hz and as velocity random
  // walk (m/s/√h), bias instability in µg, random walk in µg/√s, quantization as velocity.
  static const std::vector<TermFigure> accel = {
      {NoiseTerm::kWhite, "noise_density_ug_per_sqrt_hz", "noise density", "ug/sqrt(Hz)", 1e6},
      {NoiseTerm::kWhite, "vrw_m_per_s_per_sqrt_h", "VRW", "m/s/sqrt(h)", kMps2PerG * 60},
      {NoiseTerm::kBiasInstability, "bias_instability_ug", "bias instability", "ug", 1e6},
      {NoiseTerm::kRateRandomWalk, "random_walk_ug_per_sqrt_s", "random walk", "ug/sqrt(s)", 1e6},
      {NoiseTerm::kQuantization, "quantization_m_per_s", "quantization", "m/s", kMps2PerG},
      {NoiseTerm::kRateRamp, "ramp_ug_per_s", "ramp", "ug/s", 1e6},
  };
  if (sensor == NoiseSensor::kAccel) return accel;
  static const std::vector<TermFigure> figures = {
      {NoiseTerm::kWhite, "noise_density_dps_per_sqrt_hz", "noise density", "deg/s/sqrt(Hz)", 1},
      {NoiseTerm::kWhite, "arw_deg_per_sqrt_h", "ARW", "deg/sqrt(h)", 60},
      {NoiseTerm::kBiasInstability, "bias_instability_deg_per_h", "bias instability", "deg/h",
       3600},
      {NoiseTerm::kRateRandomWalk, "rate_random_walk_deg_per_h_per_sqrt_h", "rate random walk",
       "deg/h/sqrt(h)", 3600 * 60},
      {NoiseTerm::kQuantization, "quantization_deg", "quantization", "deg", 1},
      {NoiseTerm::kRateRamp, "rate_ramp_deg_per_h_per_h", "rate ramp", "deg/h/h", 3600 * 3600},
  };
  return figures;
}

namespace {

// "0.005 +- 1e-05 deg/s/sqrt(Hz)" for a fitted term, "< 3.2 deg/h" for an upper limit.
std::string figure_text(const TermEstimate& e, const TermFigure& f, bool with_std) {
  if (!e.fitted) return fmt::format("< {:.3g} {}", e.upper * f.scale, f.unit);
  if (!with_std) return fmt::format("{:.4g} {}", e.value * f.scale, f.unit);
  return fmt::format("{:.4g} +- {:.2g} {}", e.value * f.scale, e.std_error * f.scale, f.unit);
}

std::string terms_line(const NoiseTerms& t, bool with_std, NoiseSensor sensor) {
  std::string s;
  for (const TermFigure& f : term_figures(sensor)) {
    const TermEstimate& e = t[f.term];
    // The two minor terms only when fitted; ARW beside the noise density.
    if (!e.fitted && (f.term == NoiseTerm::kQuantization || f.term == NoiseTerm::kRateRamp))
      continue;
    if (f.key == std::string_view("arw_deg_per_sqrt_h") ||
        f.key == std::string_view("vrw_m_per_s_per_sqrt_h")) {
      s += fmt::format(" ({} {})", f.label, figure_text(e, f, false));
      continue;
    }
    if (!s.empty()) s += ", ";
    s += f.label + std::string(" ") + figure_text(e, f, with_std);
  }
  return s;
}

}  // namespace

json noise_to_json(const NoiseReport& r) {
  json j;
  j["file"] = r.file;
  j["sensor"] = to_string(r.sensor);
  j["rate_hz"] = r.rate_hz;
  j["n"] = r.n;
  j["duration_s"] = r.duration_s;
  j["gaps"] = r.gaps;
  j["warnings"] = r.warnings;
  j["from_s"] = r.from_s;
  j["to_s"] = r.to_s;
  j["motion"] = json::array();
  for (const SensorMotion& m : r.motion)
    j["motion"].push_back({{"sensor", to_string(m.sensor)},
                           {"from_s", m.span.from_s},
                           {"to_s", m.span.to_s},
                           {"peak", m.span.peak}});
  // The calibration plan's bias walk (fit.bias_rw_dps_per_sqrt_s) from this record.
  const bool gyro = r.sensor == NoiseSensor::kGyro;
  const auto walk = gyro ? common_rate_random_walk(r.axes) : std::nullopt;
  j["plan_bias_rw_dps_per_sqrt_s"] = walk ? json(*walk) : json(nullptr);
  const std::string unit = gyro ? "_dps" : "_g";
  j["axes"] = json::object();
  j["terms"] = json::object();
  j["slopes"] = json::object();
  for (int a = 0; a < 3; ++a) {
    const AxisNoise& axis = r.axes[a];
    json curve = {{"tau_s", json::array()},
                  {"adev" + unit, json::array()},
                  {"ci_low" + unit, json::array()},
                  {"ci_high" + unit, json::array()},
                  {"n", json::array()},
                  {"edf", json::array()}};
    for (const AllanPoint& p : axis.curve) {
      curve["tau_s"].push_back(p.tau_s);
      curve["adev" + unit].push_back(p.adev);
      curve["ci_low" + unit].push_back(p.ci_low);
      curve["ci_high" + unit].push_back(p.ci_high);
      curve["n"].push_back(p.n);
      curve["edf"].push_back(p.edf);
    }
    j["axes"][kAxisNames[a]] = curve;
    if (!axis.terms) {
      j["terms"][kAxisNames[a]] = nullptr;
      continue;
    }
    const NoiseTerms& t = *axis.terms;
    json terms = {{"fitted", json::array()},
                  {"quantization_shown", t.quantization_shown},
                  {"dispersion", t.dispersion},
                  {"selection", t.message}};
    for (NoiseTerm term : t.fitted()) terms["fitted"].push_back(to_string(term));
    for (const TermFigure& f : term_figures(r.sensor)) {
      const TermEstimate& e = t[f.term];
      terms[f.key] = e.fitted ? json(e.value * f.scale) : json(nullptr);
      terms[std::string(f.key) + "_std"] = e.fitted ? json(e.std_error * f.scale) : json(nullptr);
      terms[std::string(f.key) + "_upper"] = e.fitted ? json(nullptr) : json(e.upper * f.scale);
    }
    j["terms"][kAxisNames[a]] = terms;
    json slopes = json::array();
    for (const auto& s : t.slopes)
      slopes.push_back({{"tau_s", s.tau_s}, {"slope", s.slope}, {"term", s.term}});
    j["slopes"][kAxisNames[a]] = slopes;
  }
  return j;
}

std::string noise_to_text(const NoiseReport& r) {
  std::string s = fmt::format("gyrocal noise: {}: {} samples at {:.6g} Hz, {:.1f} min", r.file, r.n,
                              r.rate_hz, r.duration_s / 60);
  s += r.gaps ? fmt::format(", {} samples missing\n", r.gaps) : "\n";
  for (const auto& w : r.warnings) s += "warning: " + w + "\n";
  const bool gyro = r.sensor == NoiseSensor::kGyro;
  s += gyro ? "\noverlapping Allan deviation, deg/s (68% interval)\n"
            : "\nthe accelerometer's overlapping Allan deviation, g (68% interval)\n";
  s += fmt::format("{:>12}  {:>28}  {:>28}  {:>28}\n", "tau s", "x", "y", "z");
  const size_t rows = r.axes[0].curve.size();
  for (size_t i = 0; i < rows; ++i) {
    s += fmt::format("{:>12.6g}", r.axes[0].curve[i].tau_s);
    for (int a = 0; a < 3; ++a) {
      const AllanPoint& p = r.axes[a].curve[i];
      s += fmt::format("  {:>10.4e} [{:.3e} {:.3e}]", p.adev, p.ci_low, p.ci_high);
    }
    s += "\n";
  }
  s += "\nnoise terms (IEEE 952): value +- standard error, or < the 95 % upper limit\n";
  for (int a = 0; a < 3; ++a) {
    const AxisNoise& axis = r.axes[a];
    if (!axis.terms) {
      s += fmt::format("  {}: {}\n", kAxisNames[a], axis.terms_note);
      continue;
    }
    const NoiseTerms& t = *axis.terms;
    std::string fitted;
    for (NoiseTerm term : t.fitted())
      fitted += (fitted.empty() ? "" : ", ") + std::string(to_string(term));
    s += fmt::format("  {}: {}\n     fitted: {}; {}\n", kAxisNames[a],
                     terms_line(t, true, r.sensor), fitted, t.message);
  }
  if (!gyro) return s;
  std::string why_not;
  if (const auto walk = common_rate_random_walk(r.axes, &why_not))
    s += fmt::format(
        "\nfor the calibration plan: [fit] bias_rw_dps_per_sqrt_s = {:.2g} (the axes' rate "
        "random walk, RMS)\n",
        *walk);
  else if (r.axes[0].terms)
    s += "\nfor the calibration plan: " + why_not +
         "; keep the plan's fit.bias_rw_dps_per_sqrt_s, or record longer\n";
  return s;
}

std::vector<std::string> noise_summary_lines(const NoiseReport& r) {
  std::vector<std::string> out;
  out.push_back(fmt::format("{}{}: {:.1f} min at {:.6g} Hz", r.file,
                            r.sensor == NoiseSensor::kAccel ? " (accelerometer)" : "",
                            r.duration_s / 60, r.rate_hz));
  for (int a = 0; a < 3; ++a) {
    if (!r.axes[a].terms) continue;
    out.push_back(
        fmt::format("{}: {}", kAxisNames[a], terms_line(*r.axes[a].terms, false, r.sensor)));
  }
  return out;
}

namespace {

constexpr const char* kWalkLimitNote = "  # an upper limit: the record does not show a random walk";

}  // namespace

FilterNoise filter_noise(const NoiseReport& r) {
  FilterNoise k;
  for (const AxisNoise& a : r.axes) {
    if (!a.terms) continue;
    const TermEstimate& n = (*a.terms)[NoiseTerm::kWhite];
    const TermEstimate& w = (*a.terms)[NoiseTerm::kRateRandomWalk];
    k.density = std::max(k.density, n.fitted ? n.value : n.upper);
    const double w_value = w.fitted ? w.value : w.upper;
    if (w_value > k.walk) {
      k.walk = w_value;
      k.walk_is_limit = !w.fitted;
    }
  }
  return k;
}

std::string kalibr_imu_yaml(const NoiseReport& r, const NoiseReport* accel) {
  const FilterNoise gyro = filter_noise(r);
  std::string s;
  s += "# IMU noise model for Kalibr, from gyrocal's Allan analysis of " + r.file + "\n";
  s += "# Continuous-time parameters (the largest of the three axes):\n";
  s += "#   gyroscope_noise_density: white rate noise N, rad/s/sqrt(Hz) (= rad/sqrt(s))\n";
  s += "#   gyroscope_random_walk:   rate random walk K, rad/s^2/sqrt(Hz) (= rad/s/sqrt(s))\n";
  if (accel) {
    s += "#   accelerometer_noise_density: white noise, m/s^2/sqrt(Hz), from its ax, ay, az\n";
    s += "#   accelerometer_random_walk:   its random walk, m/s^3/sqrt(Hz)\n";
  } else {
    s += "# Kalibr also needs accelerometer_noise_density and accelerometer_random_walk "
         "(m/s^2/sqrt(Hz),\n";
    s += "# m/s^3/sqrt(Hz)); the record has no accelerometer columns: add them from your "
         "accelerometer.\n";
  }
  s += "rostopic: /imu0\n";
  s += fmt::format("update_rate: {:.6g}  # Hz\n", r.rate_hz);
  s += fmt::format("gyroscope_noise_density: {:.6e}\n", gyro.density * kRadPerDeg);
  s += fmt::format("gyroscope_random_walk: {:.6e}{}\n", gyro.walk * kRadPerDeg,
                   gyro.walk_is_limit ? kWalkLimitNote : "");
  if (accel) {
    const FilterNoise a = filter_noise(*accel);
    s += fmt::format("accelerometer_noise_density: {:.6e}\n", a.density * kMps2PerG);
    s += fmt::format("accelerometer_random_walk: {:.6e}{}\n", a.walk * kMps2PerG,
                     a.walk_is_limit ? kWalkLimitNote : "");
  }
  return s;
}

}  // namespace gyrocal
