#include "app/procedure.hpp"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <vector>

#include "core/capture_stats.hpp"
#include "core/geometry.hpp"
#include "core/observations.hpp"
#include "core/step_monitor.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_writer.hpp"
#include "io/fit_json.hpp"
#include "io/plan_file.hpp"

namespace gyrocal {

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

namespace {
// Half-written step files from a capture that was interrupted: the step is captured again.
void remove_partial_files(const std::string& session_dir) {
  std::error_code ec;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(session_dir) / "steps", ec))
    if (entry.path().extension() == ".part") std::filesystem::remove(entry.path(), ec);
}

nlohmann::json device_json(const Source& source) {
  const Channels ch = source.channels();
  return {{"rate_hz", source.nominal_rate_hz()},
          {"full_scale_dps", source.full_scale_dps()},
          {"channels", {{"accel", ch.accel}, {"mag", ch.mag}, {"temp", ch.temp}}}};
}

// Reads one step from the source through the live checks into a record, writing the samples
// with `writer` to `raw_path` when there is a writer; touches nothing else. The record's raw file,
// status and time are the caller's to set.
Result<StepRecord> measure_step(const Plan& plan, size_t index, Source& source,
                                std::optional<double> operator_rpm, SampleCsvWriter* writer,
                                const std::string& raw_path, const ProgressFn& progress) {
  const Step& step = plan.steps.at(index);
  Status began = source.begin_step(plan, step);
  if (!began) return began.error();
  const Channels channels = source.channels();
  CaptureStats stats({source.nominal_rate_hz(), source.full_scale_dps(), plan.checks.trim_to_line},
                     channels);
  std::optional<MagnetometerRateEstimator> magnetometer;
  if (channels.mag && step.role != StepRole::kStatic) magnetometer.emplace(up_axis(step));
  if (writer) {
    Status opened = writer->open(raw_path, channels);
    if (!opened) return opened.error();
  }

  StepMonitor monitor(plan, step, source.nominal_rate_hz());
  std::vector<Sample> counted;
  auto use = [&](const Sample& c) {
    stats.add(c);
    if (magnetometer) magnetometer->add(c.t_s, c.mag);
  };
  auto use_released = [&] {
    for (const Sample& c : counted) use(c);
    counted.clear();
  };

  std::vector<Sample> buffer(4096);
  StepProgress report;
  report.step = &step;
  report.index = index;
  report.count = plan.steps.size();
  double t0 = 0;
  auto next_snapshot = std::chrono::steady_clock::now();
  bool finished = false;
  while (!finished) {
    auto got = source.read(buffer);
    if (!got) return got.error();
    if (*got == 0) break;
    for (size_t i = 0; i < *got; ++i) {
      const Sample& s = buffer[i];
      if (report.samples == 0) t0 = s.t_s;
      if (!source.ends_steps_itself() && s.t_s - t0 >= step.duration_s) {
        finished = true;
        break;
      }
      if (monitor.add(s, counted))
        use(s);
      else
        use_released();
      if (writer) {
        Status written = writer->write(s);
        if (!written) return written.error();
      }
      ++report.samples;
      report.elapsed_s = s.t_s - t0;
    }
    if (progress) {
      // A display wants the checks at 2 Hz or more: refresh them twice a second of wall time
      // (a replay running far faster than real time does not pay for thousands of them).
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_snapshot) {
        const CaptureSummary so_far = stats.summary();
        report.checks =
            monitor.checks(so_far, choose_reference_rate(plan, step, std::nullopt, operator_rpm));
        next_snapshot = now + std::chrono::milliseconds(500);
      }
      progress(report);
    }
  }
  monitor.finish(counted);
  use_released();
  StepRecord record{step.id};
  record.capture = stats.summary();
  if (record.capture.n < 2)
    return Error{ErrorCode::kDevice, "step " + step.id + ": the source delivered " +
                                         std::to_string(record.capture.n) +
                                         " samples; a capture needs at least two"};
  std::optional<MagnetometerRate> mag_rate;
  if (magnetometer) {
    mag_rate = magnetometer->estimate(&record.magnetometer_note);
    record.magnetometer = mag_rate;
  }
  record.reference = choose_reference_rate(plan, step, mag_rate, operator_rpm);
  record.source_notes = source.step_notes();
  record.checks = monitor.checks(record.capture, record.reference);
  if (plan.checks.trim_to_line && !record.checks->lines.empty()) {
    const auto trimmed = stats.summary_over_whole_periods(1.0 / record.checks->lines.front().hz);
    if (trimmed) record.capture = *trimmed;
  }
  if (!record.checks->lines.empty()) {
    std::vector<double> line_hz;
    for (const SpectralLine& line : record.checks->lines) line_hz.push_back(line.hz);
    record.capture.sem_dps = stats.sem_without_lines(line_hz);
  }
  record.status =
      record.checks->overall() == CheckStatus::kFail ? StepStatus::kFailed : StepStatus::kDone;
  return record;
}
}  // namespace

Result<Procedure> Procedure::open(const ProcedureOptions& options, const ProgressFn& progress) {
  const bool resuming = SessionStore::exists(options.session_dir);
  std::optional<SessionStore> store;
  Plan plan;
  std::string source_spec;
  if (resuming) {
    auto opened = SessionStore::open(options.session_dir);
    if (!opened) return opened.error();
    store.emplace(std::move(*opened));
    plan = store->data().plan;
    if (options.plan) {
      auto asked = load_plan(*options.plan);
      if (!asked) return asked.error();
      if (plan_to_toml(*asked) != plan_to_toml(plan))
        return bad_input("session " + options.session_dir + " was made with plan '" + plan.name +
                         "', not " + *options.plan +
                         ": resume without --plan, or start a new --session");
    }
    source_spec = store->data().source_spec;
  } else {
    auto loaded = load_plan(options.plan.value_or("default"));
    if (!loaded) return loaded.error();
    plan = *loaded;
  }

  auto source = open_source(options.source.value_or(resuming ? source_spec : "sim"));
  if (!source) return source.error();
  if (resuming && (*source)->spec() != source_spec)
    return bad_input("session " + options.session_dir + " was captured from source '" +
                     source_spec + "', not '" + (*source)->spec() +
                     "': resume without --source, or start a new --session");
  Status checked = (*source)->preflight(plan);
  if (!checked) return checked.error();

  std::optional<double> rpm = options.operator_rpm;
  if (rpm && !(*rpm > 0 && *rpm < 1000)) return bad_input("--rpm must be between 0 and 1000");
  if (resuming && !rpm) rpm = store->data().operator_rpm;

  // A recorded source's steps are all measured now, before the session is touched: bad input
  // in any of its files stops the run with nothing written, and each file is read only once.
  std::vector<std::optional<Measured>> measured;
  if ((*source)->is_recorded()) {
    for (size_t i = 0; i < plan.steps.size(); ++i) {
      auto record = measure_step(plan, i, **source, rpm, nullptr, "", progress);
      if (!record) return record.error();
      measured.emplace_back(Measured{std::move(*record), (*source)->recorded_file().value_or("")});
    }
  }

  if (!resuming) {
    SessionData data;
    data.gyrocal_version = GYROCAL_VERSION;
    data.created_at = data.updated_at = utc_now_iso8601();
    data.plan = plan;
    data.source_spec = (*source)->spec();
    data.operator_rpm = rpm;
    auto created = SessionStore::create(options.session_dir, std::move(data));
    if (!created) return created.error();
    store.emplace(std::move(*created));
  } else {
    remove_partial_files(options.session_dir);
  }
  return Procedure(std::move(*store), std::move(*source), resuming, rpm, std::move(measured));
}

std::vector<size_t> Procedure::steps_to_capture() const {
  std::vector<size_t> out;
  const auto& steps = session_.data().steps;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].status != StepStatus::kDone) out.push_back(i);
  return out;
}

size_t Procedure::steps_done() const {
  size_t n = 0;
  for (const auto& s : session_.data().steps) n += s.status == StepStatus::kDone;
  return n;
}

Status Procedure::redo(const std::string& step_id) {
  StepRecord* record = session_.data().find(step_id);
  if (!record) {
    std::string ids;
    for (const auto& s : plan().steps) ids += (ids.empty() ? "" : ", ") + s.id;
    return bad_input("--redo " + step_id + ": no such step in plan '" + plan().name +
                     "' (steps: " + ids + ")");
  }
  *record = StepRecord{step_id};
  session_.data().fit = nullptr;
  session_.data().updated_at = utc_now_iso8601();
  return session_.save();
}

Result<StepRecord> Procedure::capture(size_t index, const ProgressFn& progress) {
  const Step& step = plan().steps.at(index);
  const std::string raw_file = session_.raw_file_for(step.id);
  const std::string raw_path = session_.path_of(raw_file);
  std::optional<Measured> measured;
  if (index < measured_.size()) measured.swap(measured_[index]);
  Status committed = ok_status();
  if (!measured && source_->is_recorded()) {
    // Measured again (a step redone after its capture): the file is read once more.
    auto record = measure_step(plan(), index, *source_, operator_rpm_, nullptr, "", progress);
    if (!record) return record.error();
    measured = Measured{std::move(*record), source_->recorded_file().value_or("")};
  }
  if (measured) {
    committed = copy_file_atomic(measured->recorded_file, raw_path);
  } else {
    SampleCsvWriter writer;
    auto record = measure_step(plan(), index, *source_, operator_rpm_, &writer, raw_path, progress);
    if (!record) return record.error();
    measured = Measured{std::move(*record), ""};
    committed = writer.commit();
  }
  if (!committed) return committed.error();

  StepRecord& record = measured->record;
  record.raw_file = raw_file;
  record.captured_at = utc_now_iso8601();
  SessionData& data = session_.data();
  data.steps[index] = record;
  if (data.device.empty() || data.device.is_null()) data.device = device_json(*source_);
  data.fit = nullptr;
  data.updated_at = record.captured_at;
  Status saved = session_.save();
  if (!saved) return saved.error();
  return record;
}

Result<FitReport> Procedure::fit(FitMethod method, FitLoss loss) {
  return fit_session(session_, method, loss);
}

Result<FitReport> fit_session(SessionStore& session, FitMethod method, FitLoss loss) {
  const Plan& plan = session.data().plan;
  std::vector<CapturedStep> captured;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const StepRecord& r = session.data().steps[i];
    if (r.status == StepStatus::kDone) captured.push_back({&plan.steps[i], r.capture, r.reference});
  }
  if (captured.empty())
    return bad_input("session " + session.dir() + " has no captured steps to fit");
  FitOptions options = fit_options_for(plan, captured);
  options.method = method;
  options.loss = loss;
  // A step that failed its checks is left out of the fit and named for redoing.
  for (const StepRecord& r : session.data().steps)
    if (r.status == StepStatus::kFailed) options.failed_steps.push_back(r.id);
  auto report = fit_calibration(make_observations(captured, plan.fit.use_static), options);
  if (!report) return report.error();
  SessionData& data = session.data();
  data.fit = fit_to_json(*report, data);
  data.updated_at = utc_now_iso8601();
  Status saved = session.save();
  if (!saved) return saved.error();
  return report;
}

}  // namespace gyrocal
