#include "io/noise_export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numbers>

#include "core/axis.hpp"

namespace gyrocal {

using nlohmann::json;

double arw_deg_per_sqrt_h(double n) {
  return n * 60.0;
}
double bias_instability_deg_per_h(double b) {
  return b * 3600.0;
}
double rrw_deg_per_h_per_sqrt_h(double k) {
  return k * 3600.0 * 60.0;
}

json noise_to_json(const NoiseReport& r) {
  json j;
  j["file"] = r.file;
  j["rate_hz"] = r.rate_hz;
  j["n"] = r.n;
  j["duration_s"] = r.duration_s;
  j["gaps"] = r.gaps;
  j["warnings"] = r.warnings;
  j["axes"] = json::object();
  j["terms"] = json::object();
  j["slopes"] = json::object();
  for (int a = 0; a < 3; ++a) {
    const AxisNoise& axis = r.axes[a];
    json curve = {{"tau_s", json::array()},      {"adev_dps", json::array()},
                  {"ci_low_dps", json::array()}, {"ci_high_dps", json::array()},
                  {"n", json::array()},          {"edf", json::array()}};
    for (const AllanPoint& p : axis.curve) {
      curve["tau_s"].push_back(p.tau_s);
      curve["adev_dps"].push_back(p.adev);
      curve["ci_low_dps"].push_back(p.ci_low);
      curve["ci_high_dps"].push_back(p.ci_high);
      curve["n"].push_back(p.n);
      curve["edf"].push_back(p.edf);
    }
    j["axes"][kAxisNames[a]] = curve;
    if (!axis.terms) {
      j["terms"][kAxisNames[a]] = nullptr;
      continue;
    }
    const NoiseTerms& t = *axis.terms;
    j["terms"][kAxisNames[a]] = {
        {"noise_density_dps_per_sqrt_hz", t.white},
        {"noise_density_dps_per_sqrt_hz_std", t.white_std},
        {"arw_deg_per_sqrt_h", arw_deg_per_sqrt_h(t.white)},
        {"arw_deg_per_sqrt_h_std", arw_deg_per_sqrt_h(t.white_std)},
        {"bias_instability_deg_per_h", bias_instability_deg_per_h(t.bias_instability)},
        {"bias_instability_deg_per_h_std", bias_instability_deg_per_h(t.bias_instability_std)},
        {"rate_random_walk_deg_per_h_per_sqrt_h", rrw_deg_per_h_per_sqrt_h(t.rate_random_walk)},
        {"rate_random_walk_deg_per_h_per_sqrt_h_std",
         rrw_deg_per_h_per_sqrt_h(t.rate_random_walk_std)},
        {"quantization_deg", t.quantization},
        {"quantization_deg_std", t.quantization_std},
        {"rate_ramp_deg_per_h_per_h", t.rate_ramp * 3600.0 * 3600.0},
        {"rate_ramp_deg_per_h_per_h_std", t.rate_ramp_std * 3600.0 * 3600.0}};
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
  s += "\noverlapping Allan deviation, deg/s (68% interval)\n";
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
  s += "\nnoise terms (IEEE 952), value +- standard error\n";
  for (int a = 0; a < 3; ++a) {
    const AxisNoise& axis = r.axes[a];
    if (!axis.terms) {
      s += fmt::format("  {}: {}\n", kAxisNames[a], axis.terms_note);
      continue;
    }
    const NoiseTerms& t = *axis.terms;
    s += fmt::format(
        "  {}: noise density {:.4g} +- {:.2g} deg/s/sqrt(Hz) (ARW {:.4g} deg/sqrt(h)), bias "
        "instability {:.4g} +- "
        "{:.2g} deg/h, rate random walk {:.4g} +- {:.2g} deg/h/sqrt(h)\n",
        kAxisNames[a], t.white, t.white_std, arw_deg_per_sqrt_h(t.white),
        bias_instability_deg_per_h(t.bias_instability),
        bias_instability_deg_per_h(t.bias_instability_std),
        rrw_deg_per_h_per_sqrt_h(t.rate_random_walk),
        rrw_deg_per_h_per_sqrt_h(t.rate_random_walk_std));
  }
  return s;
}

std::vector<std::string> noise_summary_lines(const NoiseReport& r) {
  std::vector<std::string> out;
  out.push_back(fmt::format("{}: {:.1f} min at {:.6g} Hz", r.file, r.duration_s / 60, r.rate_hz));
  for (int a = 0; a < 3; ++a) {
    if (!r.axes[a].terms) continue;
    const NoiseTerms& t = *r.axes[a].terms;
    out.push_back(fmt::format(
        "{}: noise density {:.3g} deg/s/sqrt(Hz) (ARW {:.3g} deg/sqrt(h)), bias instability "
        "{:.3g} deg/h, rate random walk {:.3g} deg/h/sqrt(h)",
        kAxisNames[a], t.white, arw_deg_per_sqrt_h(t.white),
        bias_instability_deg_per_h(t.bias_instability),
        rrw_deg_per_h_per_sqrt_h(t.rate_random_walk)));
  }
  return out;
}

std::string kalibr_imu_yaml(const NoiseReport& r) {
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  double density = 0, walk = 0;
  for (const AxisNoise& a : r.axes) {
    if (!a.terms) continue;
    density = std::max(density, a.terms->white);
    walk = std::max(walk, a.terms->rate_random_walk);
  }
  std::string s;
  s += "# IMU noise model for Kalibr, from gyrocal's Allan analysis of " + r.file + "\n";
  s += "# Continuous-time parameters (the largest of the three axes):\n";
  s += "#   gyroscope_noise_density: white rate noise N, rad/s/sqrt(Hz) (= rad/sqrt(s))\n";
  s += "#   gyroscope_random_walk:   rate random walk K, rad/s^2/sqrt(Hz) (= rad/s/sqrt(s))\n";
  s += "# Kalibr also needs accelerometer_noise_density and accelerometer_random_walk "
       "(m/s^2/sqrt(Hz),\n";
  s += "# m/s^3/sqrt(Hz)); gyrocal characterises the gyroscope only: add them from your "
       "accelerometer.\n";
  s += "rostopic: /imu0\n";
  s += fmt::format("update_rate: {:.6g}  # Hz\n", r.rate_hz);
  s += fmt::format("gyroscope_noise_density: {:.6e}\n", density * kRadPerDeg);
  s += fmt::format("gyroscope_random_walk: {:.6e}\n", walk * kRadPerDeg);
  return s;
}

}  // namespace gyrocal
