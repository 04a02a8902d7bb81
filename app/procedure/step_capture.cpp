#include "app/procedure/step_capture.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "app/exit/interrupt.hpp"
#include "core/model/geometry.hpp"

namespace gyrocal {

const char* to_string(CapturePhase phase) {
  switch (phase) {
    case CapturePhase::kSettling:
      return "settling";
    case CapturePhase::kAveraging:
      return "averaging";
    case CapturePhase::kDone:
      return "done";
  }
  return "?";
}

namespace {

// Where the session's clock stands at a step's first sample: its own time stamp when the
// source's stamps are on one clock for every step (a simulator's bench time, a recording's),
// the host's UTC seconds for a live device, whose stamps may restart with it.
std::optional<double> session_clock_at(const Source& source, const Sample& first) {
  if (source.shared_clock()) return first.t_s;
  if (!source.traits().live) return std::nullopt;
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

struct StepCapture::State {
  State(const Plan& p, size_t i, Source& s, std::optional<double> rpm,
        const SessionKnowledge& known)
      : plan(&p),
        step(&p.steps.at(i)),
        index(i),
        source(&s),
        operator_rpm(rpm),
        session(known),
        channels(s.channels()),
        stats({s.nominal_rate_hz(), s.full_scale_dps(), p.checks.trim_to_line}, channels),
        monitor(p, *step, s.nominal_rate_hz()),
        still(step->role != StepRole::kStatic, nominal_rate_about_up_dps(p, *step)) {
    if (channels.mag && step->role != StepRole::kStatic) magnetometer.emplace(up_axis(*step));
  }

  void use(const Sample& c) {
    if (stats.count() == 0) first_used_t = c.t_s;
    stats.add(c);
    if (magnetometer && has_reading(c.mag)) {
      magnetometer->add(c.t_s, c.mag);
      mag_trace.add(c.mag);
    }
  }
  // A rotating step begins with the platter stopped for its static window (the plan's
  // static_window_s): the accelerometer's pose and the gyro's bias, seconds before it turns.
  bool has_window() const {
    return step->role == StepRole::kStatic || plan->turntable.static_window_s > 0;
  }
  // A live step's end: its duration of turning after the platter started (the static window
  // before it), or, when it is not seen to start, the static window and the time allowed to
  // settle past the duration (the rpm check then says the platter did not turn).
  double live_end_s() const {
    if (step->role == StepRole::kStatic || !has_window()) return t0 + step->duration_s;
    if (turning_t) return *turning_t + step->duration_s;
    return t0 + plan->turntable.static_window_s + plan->checks.settle_max_s + step->duration_s;
  }
  // What the checks know beyond the samples: the static window (`window`, the one so far by
  // default) and the session's measure of the gyro's bias.
  StepContext context() const { return context(has_window() ? still.window() : std::nullopt); }
  StepContext context(const std::optional<StaticWindow>& window) const {
    return {.still = window, .session = session};
  }
  void use_released() {
    for (const Sample& c : counted) use(c);
    counted.clear();
  }
  // The magnetometer's rate so far (empty without one, or before it can tell, and why).
  std::optional<MagnetometerRate> magnetometer_rate(std::string* why_not = nullptr) const {
    return magnetometer ? magnetometer->estimate(why_not) : std::nullopt;
  }
  // The reference a record has: the magnetometer's as soon as it gives a rate.
  ReferenceRate reference(const std::optional<MagnetometerRate>& rate) const {
    return choose_reference_rate(*plan, *step, rate, operator_rpm);
  }

  const Plan* plan;
  const Step* step;
  size_t index;
  Source* source;
  std::optional<double> operator_rpm;
  SessionKnowledge session;
  Channels channels;
  CaptureStats stats;
  std::optional<MagnetometerRateEstimator> magnetometer;
  StepMonitor monitor;
  StaticWindowCollector still;  // the static window: the accelerometer's pose, the gyro's bias
  MagTrace mag_trace;           // the counted magnetometer readings, for the iron fit
  std::unique_ptr<SampleCsvWriter> writer;
  std::vector<Sample> counted, buffer;
  int64_t samples = 0;
  double t0 = 0, elapsed_s = 0;
  double first_used_t = 0;            // the first averaged sample's time stamp
  std::optional<double> turning_t;    // when the static window ended: the platter turned
  std::optional<double> clock_at_t0;  // the first sample on the session's clock
  // When the source last delivered (a live one that stays silent has stalled).
  std::chrono::steady_clock::time_point last_sample_wall = std::chrono::steady_clock::now();
  std::optional<Result<StepRecord>> record;
};

StepCapture::StepCapture(std::unique_ptr<State> state) : state_(std::move(state)) {}
StepCapture::StepCapture(StepCapture&&) noexcept = default;
StepCapture& StepCapture::operator=(StepCapture&&) noexcept = default;
StepCapture::~StepCapture() = default;

Result<StepCapture> StepCapture::begin(const Plan& plan, size_t index, Source& source,
                                       std::optional<double> operator_rpm,
                                       const std::string& raw_path,
                                       const SessionKnowledge& session) {
  GYROCAL_TRY(source.begin_step(plan, plan.steps.at(index)));
  auto state = std::make_unique<State>(plan, index, source, operator_rpm, session);
  if (!raw_path.empty()) {
    state->writer = std::make_unique<SampleCsvWriter>();
    GYROCAL_TRY(state->writer->open(raw_path, state->channels));
  }
  return StepCapture(std::move(state));
}

double StepCapture::stall_after_s() const {
  // The source's own figure; else two seconds, or twenty sample periods of a slow logger,
  // whichever is longer.
  if (const double given = state_->source->traits().stall_s; given > 0) return given;
  const double rate_hz = state_->source->nominal_rate_hz();
  return std::max(2.0, rate_hz > 0 ? 20 / rate_hz : 0.0);
}

Result<bool> StepCapture::poll(size_t max_samples, std::chrono::milliseconds timeout) {
  if (finished_) return true;
  State& s = *state_;
  s.buffer.resize(std::max<size_t>(1, max_samples));
  auto got = s.source->read(s.buffer, timeout);
  if (!got) return got.error();
  if (got->step_ended) {
    finish();
    return true;
  }
  const bool live = s.source->traits().live;
  const auto now = std::chrono::steady_clock::now();
  if (got->samples == 0) {
    const double silent_s = std::chrono::duration<double>(now - s.last_sample_wall).count();
    if (live && silent_s >= stall_after_s())
      return Error{ErrorCode::kDevice,
                   fmt::format("step {}: {} delivered nothing for {:.1f} s ({} samples before); "
                               "check the cable and the device's power, then redo the step",
                               s.step->id, s.source->spec(), silent_s, s.samples)};
    return false;
  }
  s.last_sample_wall = now;
  for (size_t i = 0; i < got->samples; ++i) {
    const Sample& sample = s.buffer[i];
    if (s.samples == 0) {
      s.t0 = sample.t_s;
      s.clock_at_t0 = session_clock_at(*s.source, sample);
    }
    if (s.has_window()) s.still.add(sample);
    if (!s.turning_t && s.step->role != StepRole::kStatic && !s.still.open())
      s.turning_t = sample.t_s;
    if (live && sample.t_s >= s.live_end_s()) {
      finish();
      return true;
    }
    if (s.monitor.add(sample, s.counted))
      s.use(sample);
    else
      s.use_released();
    if (s.writer) {
      GYROCAL_TRY(s.writer->write(sample));
    }
    ++s.samples;
    s.elapsed_s = sample.t_s - s.t0;
  }
  return false;
}

StepProgress StepCapture::progress(bool with_checks) const {
  const State& s = *state_;
  StepProgress p;
  p.step = s.step;
  p.index = s.index;
  p.count = s.plan->steps.size();
  p.elapsed_s = s.elapsed_s;
  p.duration_s = s.step->duration_s;
  p.samples = s.samples;
  p.counted = s.stats.count();
  p.phase = finished_                              ? CapturePhase::kDone
            : p.counted > 0 || s.monitor.settled() ? CapturePhase::kAveraging
                                                   : CapturePhase::kSettling;
  if (p.phase == CapturePhase::kSettling) p.waiting = s.monitor.waiting_reason();
  if (s.has_window() && s.still.open() && s.step->role != StepRole::kStatic) {
    // The static window first: the cube still, the platter stopped, then started.
    p.still_s = s.still.seconds();
    const double wanted_s = s.plan->turntable.static_window_s;
    if (*p.still_s < wanted_s)
      p.waiting = fmt::format(
          "keep the platter stopped and the cube still: {:.0f} s more (the static window: the "
          "accelerometer's pose, the gyro's bias)",
          std::ceil(wanted_s - *p.still_s));
  }
  if (p.counted > 0) {
    p.capture = s.stats.summary();
    if (with_checks) {
      p.reference = s.reference(s.magnetometer_rate());
      p.checks = s.monitor.checks(*p.capture, *p.reference, s.context());
      if (const WelchSpectrum* w = s.monitor.spectrum(); w && w->segments() > 0) {
        p.spectrum_hz = w->frequencies_hz();
        for (int a = 0; a < 3; ++a) p.spectrum_dps_per_sqrt_hz[a] = w->asd(a);
      }
    }
  }
  return p;
}

void StepCapture::finish() {
  State& s = *state_;
  finished_ = true;
  s.monitor.finish(s.counted);
  s.use_released();
  StepRecord record{s.step->id};
  record.capture = s.stats.summary();
  if (record.capture.n < 2) {
    s.record = Error{ErrorCode::kDevice, "step " + s.step->id + ": the source delivered " +
                                             std::to_string(record.capture.n) +
                                             " samples; a capture needs at least two"};
    return;
  }
  record.magnetometer = s.magnetometer_rate(&record.magnetometer_note);
  if (s.has_window()) record.static_window = s.still.window();
  if (record.magnetometer) record.mag_readings = s.mag_trace.readings();
  record.reference = s.reference(record.magnetometer);
  record.source_notes = s.source->step_notes();
  record.checks =
      s.monitor.checks(record.capture, record.reference, s.context(record.static_window));
  if (s.plan->checks.trim_to_line && !record.checks->lines.empty()) {
    const auto trimmed = s.stats.summary_over_whole_periods(1.0 / record.checks->lines.front().hz);
    if (trimmed) record.capture = *trimmed;
  }
  if (!record.checks->lines.empty()) {
    std::vector<double> line_hz;
    for (const SpectralLine& line : record.checks->lines) line_hz.push_back(line.hz);
    const LineFreeMean line_free = s.stats.without_lines(line_hz);
    record.capture.sem_dps = line_free.sem_dps;
    // The lines out of the mean too, as the magnetometer's rate has them out (a window
    // trimmed to whole periods has already left them).
    if (!record.capture.trimmed_to_s) {
      record.capture.mean_dps -= line_free.leak_dps;
      record.capture.line_leak_dps = line_free.leak_dps;
    }
  }
  if (s.clock_at_t0) record.capture.clock_start_s = *s.clock_at_t0 + (s.first_used_t - s.t0);
  if (s.clock_at_t0 && record.static_window)
    record.static_window->clock_start_s =
        *s.clock_at_t0 + (record.static_window->t_s - record.static_window->duration_s / 2 - s.t0);
  record.status =
      record.checks->overall() == CheckStatus::kFail ? StepStatus::kFailed : StepStatus::kDone;
  s.record = std::move(record);
}

Result<StepRecord> StepCapture::result() const {
  if (!finished_ || !state_->record)
    return Error{ErrorCode::kDevice, "step " + state_->step->id + " has not ended yet"};
  return *state_->record;
}

Result<std::optional<uint64_t>> StepCapture::commit_raw() {
  if (!state_->writer) return std::optional<uint64_t>();
  Status committed = state_->writer->commit();
  const uint64_t hash = state_->writer->content_hash();
  state_->writer.reset();
  if (!committed) return committed.error();
  return std::optional<uint64_t>(hash);
}

Error StepCapture::fail(Error error) {
  State& s = *state_;
  if (s.writer && s.samples > 0 && error.code == ErrorCode::kDevice) {
    auto kept = s.writer->keep_as_failed();
    s.writer.reset();
    if (kept)
      error.message += fmt::format(
          "; the {} samples read before are kept in {} for diagnosis (not part of the session)",
          s.samples, *kept);
    return error;
  }
  abort();
  return error;
}

void StepCapture::abort() {
  if (state_ && state_->writer) {
    state_->writer->abandon();
    state_->writer.reset();
  }
}

Result<StepRecord> capture_to_end(StepCapture& capture,
                                  const std::function<void(const StepProgress&)>& progress) {
  auto next_checks = std::chrono::steady_clock::now();
  std::optional<StepChecks> last_checks;  // shown until the next refresh
  std::optional<ReferenceRate> last_reference;
  for (;;) {
    if (const int signal = interrupting_signal()) {
      capture.abort();
      return Error{ErrorCode::kInterrupted,
                   fmt::format("interrupted ({}) during step {}: the step in progress is discarded",
                               strsignal(signal), capture.progress(false).step->id)};
    }
    auto ended = capture.poll();
    if (!ended) return capture.fail(ended.error());
    if (*ended) break;
    if (progress) {
      // A display wants the checks twice a second or more: refresh them twice a second of
      // wall time (a replay running far faster than real time does not pay for thousands).
      const auto now = std::chrono::steady_clock::now();
      const bool with_checks = now >= next_checks;
      if (with_checks) next_checks = now + std::chrono::milliseconds(500);
      StepProgress p = capture.progress(with_checks);
      if (p.checks) {
        last_checks = p.checks;
        last_reference = p.reference;
      } else {
        p.checks = last_checks;
        p.reference = last_reference;
      }
      progress(p);
    }
  }
  return capture.result();
}

}  // namespace gyrocal
