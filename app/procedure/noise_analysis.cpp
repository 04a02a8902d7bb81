#include "app/procedure/noise_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <future>

#include "core/noise/noise_terms.hpp"
#include "io/formats/csv_reader.hpp"
#include "io/formats/rate_log.hpp"
#include "io/logs/log_file.hpp"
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

namespace {

// The part of the record asked for, as sample indices [first, last).
struct Part {
  int64_t first = 0, last = 0;
};

Result<Part> part_of(const RateLog& log, const std::string& file, const NoiseSelection& selection) {
  const double rate = log.rate_hz;
  const double from_s = selection.from_s.value_or(0);
  const double to_s = selection.to_s.value_or(static_cast<double>(log.n) / rate);
  if (!(from_s >= 0) || !(to_s > from_s))
    return bad_input(
        fmt::format("{}: --from {:g} --to {:g}: the part must start at 0 s or later "
                    "and end after it starts",
                    file, from_s, to_s));
  Part part;
  part.first = static_cast<int64_t>(std::llround(from_s * rate));
  part.last = std::min(log.n, static_cast<int64_t>(std::llround(to_s * rate)));
  if (part.last - part.first < 2)
    return bad_input(
        fmt::format("{}: --from {:g} --to {:g} holds fewer than two of the record's "
                    "{} samples ({:.6g} s at {:.6g} Hz)",
                    file, from_s, to_s, log.n, static_cast<double>(log.n) / rate, rate));
  return part;
}

// The part's running sums: the sums are differences, so a part of them is the part's own record.
std::array<std::span<const double>, 3> sums_of(const RateLog& log, const Part& part) {
  std::array<std::span<const double>, 3> sums;
  for (int a = 0; a < 3; ++a)
    sums[a] = std::span<const double>(log.sums[a].data() + part.first,
                                      static_cast<size_t>(part.last - part.first + 1));
  return sums;
}

MotionFinding motion_in(const RateLog& log, const Part& part, NoiseSensor sensor) {
  return find_motion(
      sums_of(log, part), log.rate_hz,
      {.floor = sensor == NoiseSensor::kGyro ? kGyroMotionFloorDps : kAccelMotionFloorG});
}

}  // namespace

namespace {

// A log's topic (io/logs/): the sensor's readings and, where the topic has them, the other's.
Result<NoiseReport> analyse_log_topic(const std::string& file, const CsvReadOptions& read,
                                      const std::string& taus, bool fit_terms, NoiseSensor sensor,
                                      const NoiseSelection& selection) {
  if (read.rate_hz && !(*read.rate_hz > 0))
    return bad_input("--rate must be > 0");  // before reading
  // Both sensors' sums in the one pass over the log, its samples not kept.
  const NoiseSensor other_sensor =
      sensor == NoiseSensor::kGyro ? NoiseSensor::kAccel : NoiseSensor::kGyro;
  RateLogBuilder sums(sensor, read.rate_hz), other_sums(other_sensor, read.rate_hz);
  auto record = visit_log_topic(
      file, selection.topic, sensor == NoiseSensor::kAccel ? LogGroup::kAccel : LogGroup::kGyro,
      [&](const Sample& s) {
        sums.add(s);
        other_sums.add(s);
      },
      [&](size_t messages) {
        sums.reserve(messages);
        other_sums.reserve(messages);
      });
  if (!record) return record.error();
  const ImuTopicContent& content = record->content;
  if (!(sensor == NoiseSensor::kAccel ? content.accel : content.gyro))
    return bad_input(fmt::format("{}: topic {} has no {} readings{}", file, record->topic,
                                 sensor == NoiseSensor::kAccel ? "accelerometer" : "gyro",
                                 content.accel  ? " (--sensor accel reads its accelerometer)"
                                 : content.gyro ? " (--sensor gyro reads its gyro)"
                                                : ""));
  const std::string what = file + " (" + record->topic + ")";
  std::optional<OtherSensorMotion> other;
  if (content.gyro && content.accel) {
    auto other_log = std::move(other_sums).finish(true, what);
    if (!other_log) return other_log.error();
    auto part = part_of(*other_log, file, selection);
    if (!part) return part.error();
    other = OtherSensorMotion{other_sensor, motion_in(*other_log, *part, other_sensor)};
  }
  auto log = std::move(sums).finish(content.accel, what);
  if (!log) return log.error();
  log->notes.insert(log->notes.begin(), record->notes.begin(), record->notes.end());
  return analyse_rate_log(*log, file, taus, fit_terms, sensor, selection, other);
}

}  // namespace

Result<NoiseReport> analyse_noise_file(const std::string& file, const CsvReadOptions& read,
                                       const std::string& taus, bool fit_terms, NoiseSensor sensor,
                                       const NoiseSelection& selection) {
  if (is_log_file(file)) return analyse_log_topic(file, read, taus, fit_terms, sensor, selection);
  if (!selection.topic.empty())
    return bad_input(
        file +
        ": --topic chooses a topic of a log (a ULog, a bag, an MCAP: docs/logs.md); this "
        "is not one");
  // The record's other sensor first, in a pass of its own whose sums are gone before the
  // analysed sensor's are read: what it saw move, at one record's memory.
  std::optional<OtherSensorMotion> other;
  {
    auto reader = CsvSampleReader::open(file, read);
    if (!reader) return reader.error();
    const bool has_other = sensor == NoiseSensor::kAccel || reader->channels().accel;
    if (has_other) {
      const NoiseSensor other_sensor =
          sensor == NoiseSensor::kGyro ? NoiseSensor::kAccel : NoiseSensor::kGyro;
      auto other_log =
          load_rate_log(file, read, {.sensor = other_sensor, .hash = false, .parts = std::nullopt});
      if (!other_log) return other_log.error();
      auto part = part_of(*other_log, file, selection);
      if (!part) return part.error();
      other = OtherSensorMotion{other_sensor, motion_in(*other_log, *part, other_sensor)};
    }
  }
  auto log = load_rate_log(file, read, {.sensor = sensor, .hash = false, .parts = std::nullopt});
  if (!log) return log.error();
  return analyse_rate_log(*log, file, taus, fit_terms, sensor, selection, other);
}

namespace {

// One sensor's spans, against its noise: "1.30–2.40 s (up to 39.8 °/s) against 0.0053 °/s of
// noise in a 0.1 s mean", its peaks in °/s or mg.
std::string spans_text(const std::vector<MotionSpan>& spans, const MotionFinding& finding,
                       NoiseSensor sensor) {
  const bool gyro = sensor == NoiseSensor::kGyro;
  const char* unit = gyro ? "°/s" : "mg";
  const double scale = gyro ? 1 : 1000;
  std::string s;
  for (size_t i = 0; i < spans.size() && i < 5; ++i)
    s += fmt::format("{}{:.2f}–{:.2f} s (up to {:.3g} {})", i == 0 ? "" : ", ", spans[i].from_s,
                     spans[i].to_s, spans[i].peak * scale, unit);
  if (spans.size() > 5) s += fmt::format(" and {} more", spans.size() - 5);
  return s + fmt::format(" against {:.2g} {} of noise in a {:.1f} s mean",
                         finding.block_noise * scale, unit, finding.block_s);
}

// The longest span of [from_s, to_s) without motion, for the message's --from/--to: `spans` in
// order of their starts (two sensors' spans may overlap).
std::pair<double, double> longest_still(const std::vector<SensorMotion>& spans, double from_s,
                                        double to_s) {
  std::pair<double, double> best{from_s, from_s};
  double start = from_s;
  for (const SensorMotion& m : spans) {
    if (m.span.from_s - start > best.second - best.first) best = {start, m.span.from_s};
    start = std::max(start, m.span.to_s);
  }
  if (to_s - start > best.second - best.first) best = {start, to_s};
  return best;
}

}  // namespace

Result<NoiseReport> analyse_rate_log(const RateLog& log, const std::string& file,
                                     const std::string& taus, bool fit_terms, NoiseSensor sensor,
                                     const NoiseSelection& selection,
                                     const std::optional<OtherSensorMotion>& other) {
  auto part = part_of(log, file, selection);
  if (!part) return part.error();
  const std::array<std::span<const double>, 3> sums = sums_of(log, *part);
  const int64_t n = part->last - part->first;
  const double rate = log.rate_hz;
  auto sizes = parse_taus(taus, n, rate);
  if (!sizes) return sizes.error();
  NoiseReport report;
  report.file = file;
  report.sensor = sensor;
  report.has_accel = log.has_accel;
  report.rate_hz = rate;
  report.n = n;
  report.duration_s = static_cast<double>(n) / rate;
  if (part->first == 0 && part->last == log.n) report.duration_s = log.duration_s;
  report.from_s = static_cast<double>(part->first) / rate;
  report.to_s = report.from_s + static_cast<double>(n) / rate;
  report.gaps = log.gaps;
  const MotionFinding motion = motion_in(log, *part, sensor);
  std::vector<std::string> seen;
  auto add = [&](NoiseSensor by, const MotionFinding& finding) {
    if (finding.spans.empty()) return;
    std::vector<MotionSpan> spans = finding.spans;
    for (MotionSpan& m : spans) {
      m.from_s += report.from_s;
      m.to_s += report.from_s;
      report.motion.push_back({by, m});
    }
    seen.push_back((by == sensor               ? ""
                    : by == NoiseSensor::kGyro ? "the gyro saw "
                                               : "the accelerometer saw ") +
                   spans_text(spans, finding, by));
  };
  add(sensor, motion);
  if (other) add(other->sensor, other->finding);
  std::stable_sort(
      report.motion.begin(), report.motion.end(),
      [](const SensorMotion& a, const SensorMotion& b) { return a.span.from_s < b.span.from_s; });
  if (!report.motion.empty()) {
    std::string text = "the IMU moved: " + seen.front();
    if (seen.size() > 1) text += "; " + seen.back();
    if (!selection.allow_motion) {
      const auto [still_from, still_to] = longest_still(report.motion, report.from_s, report.to_s);
      return bad_input(fmt::format(
          "{}: {}; a noise analysis needs the IMU untouched: analyse a still part with --from S "
          "--to S (the longest: --from {:.2f} --to {:.2f}), or go on with --allow-motion",
          file, text, still_from, still_to));
    }
    report.warnings.push_back(text + " (--allow-motion: its noise is in the figures)");
  }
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
      return analyse_axis_noise(sums[a], rate, *sizes, options);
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
        r.capture.duration_s < kNoiseStepMinS)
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
      NoiseSelection whole;
      whole.allow_motion = true;
      return analyse_rate_log(*log, path, "octave", true, sensor, whole);
    };
    auto noise = analyse(NoiseSensor::kGyro);
    if (!noise) return noise.error();
    if (!noise->motion.empty()) continue;  // its noise would be the handling's
    StaticStepNoise step{r.id, std::move(*noise), std::nullopt};
    if (step.report.has_accel) {
      auto accel = analyse(NoiseSensor::kAccel);
      if (!accel) return accel.error();
      if (!accel->motion.empty()) continue;  // tilted where the gyro's rate stayed quiet
      step.accel = std::move(*accel);
    }
    out.push_back(std::move(step));
  }
  return out;
}

}  // namespace gyrocal
