#include "app/procedure/noise_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <future>

#include "core/noise/noise_terms.hpp"
#include "io/formats/rate_log.hpp"
#include "io/sources/replay_source.hpp"

namespace gyrocal {

Result<std::vector<int64_t>> parse_taus(const std::string& text, int64_t n, double rate_hz) {
  if (text == "octave") return cluster_sizes(n, TauSpacing::kOctave);
  if (text == "decade") return cluster_sizes(n, TauSpacing::kDecade);
  if (text == "all") return cluster_sizes(n, TauSpacing::kAll);
  std::vector<int64_t> m;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma - start);
    double tau = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), tau);
    if (ec != std::errc() || ptr != item.data() + item.size() || !(tau > 0))
      return bad_input("--taus: '" + item +
                       "' is not a positive number of seconds (or use octave, decade, all)");
    const auto k = static_cast<int64_t>(std::llround(tau * rate_hz));
    if (k >= 1 && 2 * k <= n && (m.empty() || m.back() != k)) m.push_back(k);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::sort(m.begin(), m.end());
  m.erase(std::unique(m.begin(), m.end()), m.end());
  if (m.empty())
    return bad_input("--taus: none of the taus fits the record (from 1/rate to half its length)");
  return m;
}

Result<NoiseReport> analyse_noise_file(const std::string& file, const CsvReadOptions& read,
                                       const std::string& taus, bool fit_terms,
                                       NoiseSensor sensor) {
  auto log = load_rate_log(file, read, {.sensor = sensor, .hash = false, .parts = std::nullopt});
  if (!log) return log.error();
  return analyse_rate_log(*log, file, taus, fit_terms, sensor);
}

Result<NoiseReport> analyse_rate_log(const RateLog& log, const std::string& file,
                                     const std::string& taus, bool fit_terms, NoiseSensor sensor) {
  const int64_t n = log.n;
  auto sizes = parse_taus(taus, n, log.rate_hz);
  if (!sizes) return sizes.error();
  NoiseReport report;
  report.file = file;
  report.sensor = sensor;
  report.has_accel = log.has_accel;
  report.rate_hz = log.rate_hz;
  report.n = n;
  report.duration_s = log.duration_s;
  report.gaps = log.gaps;
  if (const std::string short_record = short_record_warning(log.duration_s);
      fit_terms && !short_record.empty())
    report.warnings.push_back("the record " + short_record);
  for (const std::string& note : log.notes) report.warnings.push_back(note);
  if (log.gaps > 0)
    report.warnings.push_back(fmt::format(
        "{} samples are missing: the Allan deviation assumes an even record", log.gaps));
  // The axes are independent, each a pass over the record: one thread per axis.
  std::array<std::future<AxisNoise>, 3> axes;
  for (int a = 0; a < 3; ++a)
    axes[a] = std::async(std::launch::async, [&, a] {
      NoiseFitOptions options;
      options.fit_terms = fit_terms;
      return analyse_axis_noise(log.sums[a], log.rate_hz, *sizes, options);
    });
  for (int a = 0; a < 3; ++a) report.axes[a] = axes[a].get();
  return report;
}

Result<std::vector<StaticStepNoise>> analyse_static_steps(const SessionStore& session) {
  std::vector<StaticStepNoise> out;
  const SessionData& d = session.data();
  for (size_t i = 0; i < d.steps.size(); ++i) {
    const StepRecord& r = d.steps[i];
    if (d.plan.steps[i].role != StepRole::kStatic || r.status == StepStatus::kPending ||
        r.capture.duration_s < 60)
      continue;
    const std::string path = session.path_of(r.raw_file);
    const CsvReadOptions read = ReplaySource::read_options_for(d.source_spec);
    // One sensor's analysis of the step's raw file, read as it was captured.
    auto analyse = [&](NoiseSensor sensor) -> Result<NoiseReport> {
      auto log = load_rate_log(path, read, {.sensor = sensor, .hash = true, .parts = std::nullopt});
      if (!log) return log.error();
      // Noise figures of other samples than the step's would mislead (a hard-linked log
      // changed).
      if (r.raw_xxh3 && log->xxh3 != *r.raw_xxh3)
        return bad_input(raw_file_changed(r, log->xxh3) + "; capture it again (run --redo " + r.id +
                         ")");
      return analyse_rate_log(*log, path, "octave", true, sensor);
    };
    auto noise = analyse(NoiseSensor::kGyro);
    if (!noise) return noise.error();
    StaticStepNoise step{r.id, std::move(*noise), std::nullopt};
    if (step.report.has_accel) {
      auto accel = analyse(NoiseSensor::kAccel);
      if (!accel) return accel.error();
      step.accel = std::move(*accel);
    }
    out.push_back(std::move(step));
  }
  return out;
}

}  // namespace gyrocal
