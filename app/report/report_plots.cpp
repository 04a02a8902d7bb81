#include "app/report/report_plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "io/report/gnuplot.hpp"

namespace gyrocal {

namespace {

constexpr const char* kAxisColours[3] = {"#c0392b", "#27ae60", "#2c6fbb"};
constexpr const char* kAxisLabels[3] = {"x", "y", "z"};

std::string preamble(int width, int height, const std::string& title, const std::string& xlabel,
                     const std::string& ylabel) {
  return fmt::format(
      "set terminal svg size {},{} font 'sans,11' background rgb 'white'\n"
      "set title {}\nset xlabel {}\nset ylabel {}\nset grid lc rgb '#dddddd'\n"
      "set key outside right top\nset border lc rgb '#444444'\n",
      width, height, gnuplot_quoted(title), gnuplot_quoted(xlabel), gnuplot_quoted(ylabel));
}

// A datablock: rows of numbers, one line each.
std::string datablock(const std::string& name, const std::vector<std::vector<double>>& rows) {
  std::string s = "$" + name + " << EOD\n";
  for (const auto& row : rows) {
    for (size_t i = 0; i < row.size(); ++i) s += fmt::format("{}{:.9g}", i ? " " : "", row[i]);
    s += "\n";
  }
  return s + "EOD\n";
}

// The steps' ids as x tics at 1, 2, ...
std::string step_tics(const std::vector<StepPoint>& steps) {
  std::string s = "set xtics rotate by -40 (";
  for (size_t i = 0; i < steps.size(); ++i)
    s += fmt::format("{}{} {}", i ? ", " : "", gnuplot_quoted(steps[i].id), i + 1);
  return s + ")\nset xrange [0.5:" + std::to_string(steps.size() + 0.5) + "]\n";
}

}  // namespace

std::string measured_vs_expected_script(const std::vector<StepPoint>& steps) {
  std::vector<std::vector<double>> rows;
  for (size_t i = 0; i < steps.size(); ++i) {
    const StepPoint& p = steps[i];
    const Eigen::Vector3d raw = p.measured - p.expected,
                          model = p.measured - p.residual - p.expected;
    rows.push_back({double(i + 1), raw.x(), raw.y(), raw.z(), model.x(), model.y(), model.z()});
  }
  std::string s =
      preamble(900, 420, "measured − expected rate per step (points) and the fitted model (lines)",
               "step", "°/s");
  s += step_tics(steps) + datablock("d", rows) + "plot ";
  for (int a = 0; a < 3; ++a)
    s += fmt::format(
        "{}$d using ($1+{:.2f}):{} with points pt 7 ps 0.8 lc rgb '{}' title 'measured {}', "
        "$d using 1:{} with lines lw 1.5 lc rgb '{}' title 'model {}'",
        a ? ", " : "", 0.12 * (a - 1), 2 + a, kAxisColours[a], kAxisLabels[a], 5 + a,
        kAxisColours[a], kAxisLabels[a]);
  return s + "\n";
}

std::string residuals_script(const std::vector<StepPoint>& steps) {
  std::vector<std::vector<double>> rows;
  for (size_t i = 0; i < steps.size(); ++i) {
    const StepPoint& p = steps[i];
    rows.push_back({double(i + 1), p.residual.x(), p.residual.y(), p.residual.z(), p.sigma.x(),
                    p.sigma.y(), p.sigma.z()});
  }
  std::string s = preamble(900, 380, "residual per step, ±1σ", "step", "°/s");
  s += step_tics(steps) + datablock("d", rows) + "set xzeroaxis lt -1\nplot ";
  for (int a = 0; a < 3; ++a)
    s += fmt::format(
        "{}$d using ($1+{:.2f}):{}:{} with yerrorbars pt 7 ps 0.7 lc rgb '{}' title '{}'",
        a ? ", " : "", 0.15 * (a - 1), 2 + a, 5 + a, kAxisColours[a], kAxisLabels[a]);
  return s + "\n";
}

std::string spectrum_script(const std::string& step_id, const std::vector<double>& hz,
                            const std::array<std::vector<double>, 3>& asd,
                            const std::vector<SpectralLine>& lines) {
  std::vector<std::vector<double>> rows;
  for (size_t k = 1; k < asd[0].size() && k < hz.size(); ++k)  // without DC: the step's mean
    rows.push_back({hz[k], std::max(asd[0][k], 1e-12), std::max(asd[1][k], 1e-12),
                    std::max(asd[2][k], 1e-12)});
  std::string s =
      preamble(900, 340, "step " + step_id + ": amplitude spectral density", "Hz", "°/s/√Hz");
  // Log frequency: the platter's tenths of a hertz and a fast IMU's kilohertz on one plot.
  s += "set logscale xy\nset format y '10^{%L}'\n";
  for (size_t i = 0; i < lines.size() && i < 8; ++i)
    s += fmt::format(
        "set label {} {} at {:.6g}, graph 0.92 center textcolor rgb '{}' font 'sans,9'\n"
        "set arrow {} from {:.6g}, graph 0 to {:.6g}, graph 0.88 nohead dt 2 lc rgb '#888888'\n",
        i + 1, gnuplot_quoted(fmt::format("{:.2f} Hz {}", lines[i].hz, kind_name(lines[i]))),
        lines[i].hz, kAxisColours[std::clamp(lines[i].axis, 0, 2)], i + 1, lines[i].hz,
        lines[i].hz);
  s += datablock("d", rows) + "plot ";
  for (int a = 0; a < 3; ++a)
    s += fmt::format("{}$d using 1:{} with lines lw 1.2 lc rgb '{}' title '{}'", a ? ", " : "",
                     2 + a, kAxisColours[a], kAxisLabels[a]);
  return s + "\n";
}

std::string trace_script(const std::string& step_id, const std::vector<double>& t,
                         const std::array<std::vector<double>, 3>& rate,
                         const Eigen::Vector3d& mean) {
  std::vector<std::vector<double>> rows;
  for (size_t i = 0; i < t.size(); ++i)
    rows.push_back({t[i], rate[0][i] - mean.x(), rate[1][i] - mean.y(), rate[2][i] - mean.z()});
  std::string s = preamble(900, 300,
                           fmt::format("step {}: rate about its mean ({:.3f}, {:.3f}, {:.3f}) °/s",
                                       step_id, mean.x(), mean.y(), mean.z()),
                           "s", "°/s");
  s += datablock("d", rows) + "plot ";
  for (int a = 0; a < 3; ++a)
    s += fmt::format("{}$d using 1:{} with lines lw 0.8 lc rgb '{}' title '{}'", a ? ", " : "",
                     2 + a, kAxisColours[a], kAxisLabels[a]);
  return s + "\n";
}

std::string allan_script(const std::string& title, const std::array<AxisNoise, 3>& axes,
                         const std::string& unit) {
  std::string s = preamble(900, 460, title, "τ (s)", "Allan deviation (" + unit + ")");
  s += "set logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\n";
  std::string plots;
  for (int a = 0; a < 3; ++a) {
    std::vector<std::vector<double>> rows, model;
    for (const AllanPoint& p : axes[a].curve)
      if (p.adev > 0) rows.push_back({p.tau_s, p.adev, std::max(p.ci_low, 1e-15), p.ci_high});
    if (rows.empty()) continue;
    s += datablock(fmt::format("a{}", a), rows);
    plots += fmt::format(
        "{}$a{} using 1:3:4 with filledcurves fs transparent solid 0.18 noborder lc rgb '{}' "
        "notitle, "
        "$a{} using 1:2 with linespoints pt 7 ps 0.5 lw 1.2 lc rgb '{}' title '{}'",
        plots.empty() ? "" : ", ", a, kAxisColours[a], a, kAxisColours[a], kAxisLabels[a]);
    if (axes[a].terms) {
      const double lo = axes[a].curve.front().tau_s, hi = axes[a].curve.back().tau_s;
      for (int k = 0; k <= 40; ++k) {
        const double tau = lo * std::pow(hi / lo, k / 40.0);
        model.push_back({tau, std::sqrt(model_avar(*axes[a].terms, tau))});
      }
      s += datablock(fmt::format("m{}", a), model);
      plots += fmt::format(
          ", $m{} using 1:2 with lines dt 2 lw 1.2 lc rgb '{}' title '{} model ({} terms)'", a,
          kAxisColours[a], kAxisLabels[a], axes[a].terms->fitted().size());
    }
  }
  if (plots.empty())
    return s +
           "set label 1 'no Allan points' at graph 0.5, 0.5 center\nplot [1:10] [1:10] NaN "
           "notitle\n";
  // The slopes that name the terms: τ^−1 Q, τ^−1/2 N, τ^0 B, τ^+1/2 K, τ^+1 R.
  s += "set label 10 'slopes: −1 quantisation, −½ white (ARW), 0 bias instability, +½ rate random "
       "walk, +1 ramp' at "
       "graph 0.01, graph -0.16 font 'sans,9'\nset bmargin 6\n";
  return s + "plot " + plots + "\n";
}

std::string temperature_script(const std::vector<TemperaturePoint>& points,
                               const std::optional<std::pair<double, double>>& range_c,
                               double reference_c, const Eigen::Vector3d& bias0,
                               const Eigen::Vector3d& slope) {
  std::string s = preamble(900, 360, "bias against temperature", "°C", "°/s");
  std::vector<std::vector<double>> rows;
  for (const TemperaturePoint& p : points)
    rows.push_back({p.temp_c, p.bias_dps.x(), p.bias_dps.y(), p.bias_dps.z()});
  std::string plots;
  if (!rows.empty()) {
    s += datablock("p", rows);
    for (int a = 0; a < 3; ++a)
      plots +=
          fmt::format("{}$p using 1:{} with points pt 7 ps 0.9 lc rgb '{}' title 'static step {}'",
                      plots.empty() ? "" : ", ", 2 + a, kAxisColours[a], kAxisLabels[a]);
  }
  if (range_c) {
    std::vector<std::vector<double>> line;
    for (double t : {range_c->first, range_c->second}) {
      const Eigen::Vector3d b = bias0 + slope * (t - reference_c);
      line.push_back({t, b.x(), b.y(), b.z()});
    }
    s += datablock("f", line);
    for (int a = 0; a < 3; ++a)
      plots += fmt::format("{}$f using 1:{} with lines lw 1.5 lc rgb '{}' title 'fitted b_{}(T)'",
                           plots.empty() ? "" : ", ", 2 + a, kAxisColours[a], kAxisLabels[a]);
  }
  return s + "plot " + plots + "\n";
}

std::string gravity_script(const std::vector<GravityPoint>& poses, double gravity_g) {
  std::vector<std::vector<double>> rows;
  std::string tics = "set xtics rotate by -40 (";
  for (size_t i = 0; i < poses.size(); ++i) {
    rows.push_back({double(i + 1), poses[i].raw_g, poses[i].calibrated_g, poses[i].sigma_g});
    tics += fmt::format("{}{} {}", i ? ", " : "", gnuplot_quoted(poses[i].id), i + 1);
  }
  std::string s = preamble(900, 380, "accelerometer: |a| per pose, ±1σ", "pose", "g");
  s += tics + ")\n" + fmt::format("set xrange [0.5:{}]\n", poses.size() + 0.5) +
       datablock("d", rows);
  s += fmt::format(
      "plot {:.9g} with lines dt 2 lc rgb '#888888' title 'gravity', "
      "$d using ($1-0.08):2:4 with yerrorbars pt 6 ps 0.8 lc rgb '#888888' title 'raw', "
      "$d using ($1+0.08):3:4 with yerrorbars pt 7 ps 0.8 lc rgb '{}' title 'calibrated'\n",
      gravity_g, kAxisColours[2]);
  return s;
}

std::string field_script(const std::vector<FieldTrace>& steps, double field_norm) {
  std::vector<std::vector<double>> rows;
  std::string tics = "set xtics rotate by -40 (";
  size_t k = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    tics += fmt::format("{}{} {}", i ? ", " : "", gnuplot_quoted(steps[i].id), k);
    for (size_t j = 0; j < steps[i].raw.size() && j < steps[i].calibrated.size(); ++j, ++k)
      rows.push_back({double(k), steps[i].raw[j], steps[i].calibrated[j]});
  }
  std::string s =
      preamble(900, 380, "magnetometer: the field's magnitude over each step's readings",
               "reading (step by step)", "|m| (the magnetometer's unit)");
  s += tics + ")\n" + datablock("d", rows);
  s += fmt::format(
      "plot $d using 1:2 with points pt 7 ps 0.25 lc rgb '#999999' title 'raw', "
      "$d using 1:3 with points pt 7 ps 0.25 lc rgb '{}' title 'calibrated', "
      "{:.9g} with lines dt 2 lc rgb '#333333' title 'fitted field'\n",
      kAxisColours[2], field_norm);
  return s;
}

std::string history_script(const std::string& title, const std::string& unit,
                           const std::vector<HistorySeries>& series) {
  constexpr const char* kColours[6] = {"#c0392b", "#27ae60", "#2c6fbb",
                                       "#8e44ad", "#d35400", "#16a085"};
  std::string s = preamble(900, 300, title, "date (UTC)", unit);
  // The dates read by gnuplot itself: calibrations minutes or years apart on one axis.
  s += "set xdata time\nset timefmt '%Y-%m-%dT%H:%M:%SZ'\nset format x \"%Y-%m-%d\\n%H:%M\"\n";
  s += "set offsets graph 0.05, graph 0.05, 0, 0\n";
  for (size_t k = 0; k < series.size(); ++k) {
    const HistorySeries& h = series[k];
    s += fmt::format("$d{} << EOD\n", k);
    for (size_t i = 0; i < h.value.size() && i < h.at_utc.size() && i < h.half_width_95.size(); ++i)
      s += fmt::format("{} {:.12g} {:.6g}\n", h.at_utc[i], h.value[i], h.half_width_95[i]);
    s += "EOD\n";
  }
  s += "plot ";
  for (size_t k = 0; k < series.size(); ++k)
    s += fmt::format("{}$d{} using 1:2:3 with yerrorlines pt 7 ps 0.7 lw 1.2 lc rgb '{}' title {}",
                     k ? ", " : "", k, kColours[k % 6], gnuplot_quoted(series[k].name));
  return s + "\n";
}

}  // namespace gyrocal
