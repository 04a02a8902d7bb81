#include "app/procedure/procedure.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "app/procedure/plan_advice.hpp"
#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/checks/capture_stats.hpp"
#include "core/checks/step_monitor.hpp"
#include "core/fit/identifiability.hpp"
#include "core/fit/observations.hpp"
#include "core/model/geometry.hpp"
#include "io/files/atomic_file.hpp"
#include "io/formats/plan_file.hpp"
#include "io/session/fit_record.hpp"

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
  nlohmann::json j = {{"rate_hz", source.nominal_rate_hz()},
                      {"full_scale_dps", source.full_scale_dps()},
                      {"channels", {{"accel", ch.accel}, {"mag", ch.mag}, {"temp", ch.temp}}}};
  if (const std::string id = source.identity(); !id.empty()) j["identity"] = id;
  return j;
}

// A step kept as a hard link shares its file with the outside: the steps whose file has
// changed since (its hash differs), by index, with what changed. They are captured again.
std::vector<std::pair<size_t, std::string>> changed_links(const SessionStore& store) {
  std::vector<std::pair<size_t, std::string>> out;
  const std::vector<StepRecord>& steps = store.data().steps;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].raw_kept == KeptAs::kHardLink)
      if (auto problem = raw_file_problem(store, steps[i]))
        out.emplace_back(i, std::move(*problem));
  return out;
}

// Sets the changed steps back to pending (the fit with them) and says so.
Result<std::vector<std::string>> reset_changed(
    SessionStore& store, const std::vector<std::pair<size_t, std::string>>& changed) {
  std::vector<std::string> notes;
  for (const auto& [index, problem] : changed) {
    StepRecord& r = store.data().steps[index];
    r = StepRecord(r.id);
    notes.push_back(problem + "; the step is captured again");
  }
  if (!notes.empty()) {
    store.data().fit.reset();
    store.data().updated_at = utc_now_iso8601();
    GYROCAL_TRY(store.save());
  }
  return notes;
}

// Reads one step of a recorded source through the live checks into a record, writing nothing.
Result<StepRecord> measure_recorded_step(const Plan& plan, size_t index, Source& source,
                                         std::optional<double> operator_rpm,
                                         const ProgressFn& progress) {
  auto capture = StepCapture::begin(plan, index, source, operator_rpm, "");
  if (!capture) return capture.error();
  return capture_to_end(*capture, progress);
}
}  // namespace

Result<std::vector<std::optional<Procedure::Measured>>> Procedure::measure_recorded(
    const Plan& plan, Source& source, std::optional<double> rpm, const ProgressFn& progress,
    const std::vector<bool>& wanted) {
  // Reading a recorded step has no side effects, so the steps are shared out between as many
  // workers as the machine has cores, each reading through its own opening of the source; the
  // steps are taken in plan order, so every step before a failing one is measured and the
  // error reported is the first in plan order, as if they were read one by one.
  const size_t steps = plan.steps.size();
  std::vector<size_t> order;  // the wanted steps, in plan order
  for (size_t i = 0; i < steps; ++i)
    if (wanted[i]) order.push_back(i);
  const size_t workers =
      std::clamp<size_t>(std::thread::hardware_concurrency(), 1, std::max<size_t>(order.size(), 1));
  std::vector<std::unique_ptr<Source>> openings;  // the workers' after the first's
  for (size_t w = 1; w < workers; ++w) {
    auto opened = open_source(source.spec());
    if (!opened) return opened.error();
    openings.push_back(std::move(*opened));
  }
  std::vector<std::optional<Result<Measured>>> results(steps);
  std::atomic<size_t> next{0};  // into `order`
  std::atomic<bool> failed{false};
  std::mutex progress_lock;
  ProgressFn report;
  if (progress)
    report = [&](const StepProgress& p) {
      const std::lock_guard<std::mutex> lock(progress_lock);
      progress(p);
    };
  auto work = [&](Source& from) {
    for (size_t k = next++; k < order.size() && !failed; k = next++) {
      const size_t i = order[k];
      // An exception here would end the process past the command's error handling: it is
      // carried to the caller as the step's error.
      auto record = [&]() -> Result<StepRecord> {
        try {
          return measure_recorded_step(plan, i, from, rpm, report);
        } catch (const std::bad_alloc&) {
          return io_error("step " + plan.steps[i].id + ": out of memory while reading it");
        } catch (const std::exception& e) {
          return io_error("step " + plan.steps[i].id + ": " + e.what());
        }
      }();
      // The file that holds the step's samples as the session keeps them; none for a part of
      // one recording or a step's log, whose samples the session writes anew.
      const std::optional<RecordedFile> file = from.recorded_file();
      if (!record) {
        failed = true;
        results[i] = record.error();
      } else {
        results[i] = Measured{std::move(*record), file};
      }
    }
  };
  std::vector<std::thread> threads;
  for (const auto& opening : openings) threads.emplace_back(work, std::ref(*opening));
  work(source);
  for (std::thread& t : threads) t.join();
  std::vector<std::optional<Measured>> measured(steps);
  for (const size_t i : order) {
    if (!results[i]) break;  // after a failure: never taken
    if (!*results[i]) return results[i]->error();
    measured[i] = std::move(*results[i]).value();
  }
  return measured;
}

namespace {

Error cannot_complete_a_recording() {
  return bad_input(
      "a recorded source has samples only for the steps it was recorded with: the plan cannot "
      "be completed on a replay (capture the added steps from the device)");
}

// The session resumed (with its own plan, which --plan may only repeat) or the plan of a new one.
struct Opening {
  std::optional<SessionStore> store;
  Plan plan;
};

Result<Opening> open_or_plan(const ProcedureOptions& options, bool resuming) {
  Opening o;
  if (!resuming) {
    auto loaded = load_plan(options.plan.value_or("default"));
    if (!loaded) return loaded.error();
    o.plan = *loaded;
    return o;
  }
  auto opened = SessionStore::open(options.session_dir);
  if (!opened) return opened.error();
  o.store.emplace(std::move(*opened));
  o.plan = o.store->data().plan;
  if (options.plan) {
    auto asked = load_plan(*options.plan);
    if (!asked) return asked.error();
    // The plan it was made with: steps added at the bench since do not make it another.
    if (plan_to_toml(*asked) != plan_to_toml(o.store->data().original_plan()))
      return bad_input("session " + options.session_dir + " was made with plan '" + o.plan.name +
                       "', not " + *options.plan +
                       ": resume without --plan, or start a new --session");
  }
  return o;
}

// The source: the session's own on resume (--source may only repeat it), checked against the
// plan before anything is captured.
Result<std::unique_ptr<Source>> open_checked_source(const ProcedureOptions& options,
                                                    const Opening& o) {
  const std::string stored = o.store ? o.store->data().source_spec : "sim";
  auto source = open_source(options.source.value_or(stored));
  if (!source) return source.error();
  if (o.store && (*source)->spec() != stored)
    return bad_input("session " + options.session_dir + " was captured from source '" + stored +
                     "', not '" + (*source)->spec() +
                     "': resume without --source, or start a new --session");
  GYROCAL_TRY((*source)->preflight(o.plan));
  return source;
}

Result<SessionStore> create_session(const ProcedureOptions& options, const Plan& plan,
                                    const Source& source, std::optional<double> rpm) {
  SessionData data;
  data.gyrocal_version = GYROCAL_VERSION;
  data.created_at = data.updated_at = utc_now_iso8601();
  data.plan = plan;
  data.source_spec = source.spec();
  data.operator_rpm = rpm;
  return SessionStore::create(options.session_dir, std::move(data));
}

}  // namespace

Result<Procedure> Procedure::open(const ProcedureOptions& options, const ProgressFn& progress) {
  const bool resuming = SessionStore::exists(options.session_dir);
  auto opening = open_or_plan(options, resuming);
  if (!opening) return opening.error();
  std::optional<SessionStore>& store = opening->store;
  const Plan& plan = opening->plan;
  // A plan that cannot determine every parameter is refused before its first step: on a live
  // bench the operator would place every cube for nothing.
  if (const Identifiability id = plan_identifiability(plan); !id.complete)
    return Error{ErrorCode::kUnidentified,
                 fmt::format("plan '{}' cannot identify {}: {}; nothing was captured (gyrocal "
                             "plan check --plan FILE names the steps to add)",
                             plan.name, joined(id.unidentified), id.explanation)};
  auto source = open_checked_source(options, *opening);
  if (!source) return source.error();
  if (options.complete && (*source)->traits().recorded) return cannot_complete_a_recording();

  std::optional<double> rpm = options.operator_rpm;
  if (rpm && !plausible_rpm(*rpm))
    return bad_input(fmt::format("--rpm must be between 0 and {:g}", kMaxTurntableRpm));
  if (resuming && !rpm) rpm = store->data().operator_rpm;

  // What a run will capture: every step, or on resume those not done and the hard-linked ones
  // whose log has changed since. A recorded source's are measured now, before the session is
  // touched: bad input in any of those files stops the run with nothing written, and each file
  // is read only once.
  std::vector<std::pair<size_t, std::string>> changed;
  std::vector<bool> wanted(plan.steps.size(), true);
  if (resuming) {
    changed = changed_links(*store);
    for (size_t i = 0; i < wanted.size(); ++i)
      wanted[i] = store->data().steps[i].status != StepStatus::kDone;
    for (const auto& c : changed) wanted[c.first] = true;
  }
  std::vector<std::optional<Measured>> measured;
  if ((*source)->traits().recorded && options.measure_recordings_first) {
    auto all = measure_recorded(plan, **source, rpm, progress, wanted);
    if (!all) return all.error();
    measured = std::move(*all);
  }

  std::vector<std::string> notes;
  if (resuming) {
    remove_partial_files(options.session_dir);
    auto reset = reset_changed(*store, changed);
    if (!reset) return reset.error();
    notes = std::move(*reset);
  } else {
    auto created = create_session(options, plan, **source, rpm);
    if (!created) return created.error();
    store.emplace(std::move(*created));
  }
  for (const std::string& note : (*source)->notes()) notes.push_back(note);
  return Procedure(std::move(*store), std::move(*source), resuming, rpm, std::move(measured),
                   std::move(notes));
}

Status Procedure::reopen_source() {
  const std::string spec = session_.data().source_spec;
  source_->close();
  auto source = open_source(spec);
  if (!source) return source.error();
  source_ = std::move(*source);
  return ok_status();
}

std::vector<size_t> Procedure::steps_to_capture() const {
  std::vector<size_t> out;
  const auto& steps = session_.data().steps;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].status != StepStatus::kDone || redo_.count(i)) out.push_back(i);
  return out;
}

size_t Procedure::steps_done() const {
  size_t n = 0;
  for (const auto& s : session_.data().steps) n += s.status == StepStatus::kDone;
  return n;
}

Status Procedure::redo(const std::string& step_id) {
  const auto& steps = plan().steps;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].id == step_id) {
      redo_.insert(i);  // the old capture stays in the session until the new one is committed
      return ok_status();
    }
  std::string ids;
  for (const auto& s : steps) ids += (ids.empty() ? "" : ", ") + s.id;
  return bad_input("--redo " + step_id + ": no such step in plan '" + plan().name +
                   "' (steps: " + ids + ")");
}

std::string Procedure::raw_path_of(size_t index) const {
  return session_.path_of(session_.raw_file_for(plan().steps.at(index).id));
}

namespace {
// What the session's done steps measured, for the next step's checks: the gyro's bias, the mean
// of their static windows' readings (it wanders by hundredths of a °/s between them, a turning
// platter reads hundreds), and the accelerometer's error, its rotating steps' windows against
// their up axes (their spin axes confirmed the placements).
SessionKnowledge session_knowledge(const SessionData& session, bool has_accel) {
  SessionKnowledge k;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> poses;
  for (size_t i = 0; i < session.steps.size(); ++i) {
    const StepRecord& r = session.steps[i];
    if (r.status != StepStatus::kDone || !r.static_window) continue;
    sum += r.static_window->gyro_mean_dps;
    ++n;
    const Step& step = session.plan.steps.at(i);
    // Only poses the spin axis confirmed: a step kept despite a failed pose is not where its
    // plan says.
    const bool confirmed = r.checks && r.checks->pose.status != CheckStatus::kFail;
    if (has_accel && confirmed && step.role != StepRole::kStatic &&
        r.static_window->accel_mean_g.norm() > 0.1)
      poses.emplace_back(up_axis(step), r.static_window->accel_mean_g);
  }
  if (n > 0) k.gyro_bias_dps = sum / n;
  k.accel = fit_accel_correction(poses);
  return k;
}
}  // namespace

Result<StepCapture> Procedure::begin_capture(size_t index) {
  // A recorded source's samples are its file: the session copies it at commit.
  const std::string raw_path = source_->traits().recorded ? std::string() : raw_path_of(index);
  return StepCapture::begin(plan(), index, *source_, operator_rpm_, raw_path,
                            session_knowledge(session_.data(), source_->channels().accel));
}

Result<StepRecord> Procedure::commit(size_t index, StepCapture& capture, bool keep_failed) {
  auto record = capture.result();
  if (!record) {
    capture.abort();
    return record.error();
  }
  if (keep_failed && record->status == StepStatus::kFailed) {
    std::string problems;
    for (const std::string& p : record->checks->problems())
      problems += (problems.empty() ? "" : "; ") + p;
    record->source_notes.push_back("kept by the operator despite its failed checks: " + problems);
    record->status = StepStatus::kDone;
  }
  if (source_->traits().recorded) {
    GYROCAL_TRY(keep_or_write_recorded(index, source_->recorded_file(), *record));
  } else {
    auto hash = capture.commit_raw();
    if (!hash) return hash.error();
    record->raw_xxh3 = *hash;
  }
  return store(index, std::move(*record));
}

Status Procedure::keep_or_write_recorded(size_t index, const std::optional<RecordedFile>& file,
                                         StepRecord& record) {
  return file ? keep_recorded(index, *file, record) : write_recorded_step(index, record);
}

// A recorded step whose samples are not in a file the session can keep (a part of one
// recording, a step's log): read again from the source and written as the step's raw file.
Status Procedure::write_recorded_step(size_t index, StepRecord& record) {
  GYROCAL_TRY(source_->begin_step(plan(), plan().steps.at(index)));
  SampleCsvWriter writer;
  GYROCAL_TRY(writer.open(raw_path_of(index), source_->channels()));
  std::vector<Sample> buffer(4096);
  for (;;) {
    auto got = source_->read(buffer, std::chrono::milliseconds(0));
    if (!got) return got.error();
    if (got->step_ended) break;
    for (size_t i = 0; i < got->samples; ++i) GYROCAL_TRY(writer.write(buffer[i]));
  }
  GYROCAL_TRY(writer.commit());
  record.raw_xxh3 = writer.content_hash();
  return ok_status();
}

Status Procedure::keep_recorded(size_t index, const RecordedFile& file, StepRecord& record) {
  // Measured from the file as it was then: a logger still appending to it, or an edit since,
  // would leave the session a file that is not what its record says.
  struct stat now {};
  if (::stat(file.path.c_str(), &now) != 0)
    return io_error(fmt::format("{}: cannot read it again: {}", file.path, std::strerror(errno)));
  const int64_t modified_ns =
      static_cast<int64_t>(now.st_mtim.tv_sec) * 1'000'000'000 + now.st_mtim.tv_nsec;
  if (static_cast<uint64_t>(now.st_size) != file.bytes || modified_ns != file.modified_ns)
    return bad_input(fmt::format(
        "{} changed while gyrocal read it ({} bytes read, {} now): let whatever writes it finish, "
        "then run again",
        file.path, file.bytes, now.st_size));
  auto kept = keep_file_atomic(file.path, raw_path_of(index));
  if (!kept) return kept.error();
  record.raw_xxh3 = file.xxh3;
  record.raw_kept = *kept;
  return ok_status();
}

Status Procedure::set_operator_rpm(double rpm) {
  if (!plausible_rpm(rpm))
    return bad_input(
        fmt::format("a tachometer reading is between 0 and {:g} rpm", kMaxTurntableRpm));
  operator_rpm_ = rpm;
  session_.data().operator_rpm = rpm;
  session_.data().updated_at = utc_now_iso8601();
  return session_.save();
}

Result<StepRecord> Procedure::store(size_t index, StepRecord record) {
  const Step& step = plan().steps.at(index);
  record.raw_file = session_.raw_file_for(step.id);
  record.captured_at = utc_now_iso8601();
  SessionData& data = session_.data();
  data.steps[index] = record;
  if (data.device.empty() || data.device.is_null()) data.device = device_json(*source_);
  data.fit.reset();
  data.updated_at = record.captured_at;
  GYROCAL_TRY(session_.save());
  redo_.erase(index);
  return record;
}

Result<StepRecord> Procedure::capture(size_t index, const ProgressFn& progress) {
  std::optional<Measured> measured;
  if (index < measured_.size()) measured.swap(measured_[index]);
  if (measured) {
    // Measured when the session was opened, without the steps before it: judged again now
    // with what they measured (judge_with_session), and the file kept.
    StepRecord& record = measured->record;
    if (record.checks) {
      judge_with_session(plan(), plan().steps.at(index), record.capture, record.static_window,
                         session_knowledge(session_.data(), source_->channels().accel),
                         *record.checks);
      record.status =
          record.checks->overall() == CheckStatus::kFail ? StepStatus::kFailed : StepStatus::kDone;
    }
    GYROCAL_TRY(keep_or_write_recorded(index, measured->file, measured->record));
    return store(index, std::move(measured->record));
  }
  auto capture = begin_capture(index);
  if (!capture) return capture.error();
  auto record = capture_to_end(*capture, progress);
  if (!record) {
    capture->abort();
    return record.error();
  }
  return commit(index, *capture);
}

Result<PlanExtension> Procedure::complete_plan() {
  if (source_->traits().recorded) return cannot_complete_a_recording();
  SessionData& data = session_.data();
  const AdvisorInputs in = advisor_inputs_from(data, source_->channels().mag);
  auto done = completion_of(data.plan, in.prediction);
  if (!done) return done.error();
  PlanExtension extension{utc_now_iso8601(), {}, completion_text(*done)};
  if (done->added.empty()) return extension;
  Status valid = validate_plan(done->plan);
  if (!valid) return valid.error();
  for (const Step& s : done->added) {
    extension.step_ids.push_back(s.id);
    data.steps.emplace_back(s.id);
  }
  data.plan = done->plan;
  data.plan_extensions.push_back(extension);
  data.fit.reset();  // the plan it was fitted on has changed
  data.updated_at = extension.at;
  GYROCAL_TRY(session_.save());
  return extension;
}

Status Procedure::replace_plan(const Plan& plan) {
  if (steps_done() > 0 || !redo_.empty())
    return bad_input("the session has captured steps: its plan stays (start a new --session)");
  Status valid = validate_plan(plan);
  if (!valid) return valid;
  Status checked = source_->preflight(plan);
  if (!checked) return checked;
  SessionData& data = session_.data();
  data.plan = plan;
  data.steps.clear();
  for (const Step& s : plan.steps) data.steps.emplace_back(s.id);
  data.plan_extensions.clear();
  data.fit.reset();
  data.updated_at = utc_now_iso8601();
  measured_.clear();
  return session_.save();
}

Result<FitReport> Procedure::fit(FitMethod method, FitLoss loss) {
  return fit_session(session_, method, loss);
}

Result<FitReport> fit_session(SessionStore& session, FitMethod method, FitLoss loss) {
  const Plan& plan = session.data().plan;
  std::vector<CapturedStep> captured;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const StepRecord& r = session.data().steps[i];
    if (r.status == StepStatus::kDone)
      captured.push_back({&plan.steps[i], r.capture, r.reference, r.static_window});
  }
  // A step that failed its checks is left out of the fit and named for redoing.
  std::vector<std::string> failed;
  for (const StepRecord& r : session.data().steps)
    if (r.status == StepStatus::kFailed) failed.push_back(r.id);
  if (captured.empty() && !failed.empty())
    return Error{ErrorCode::kChecksFailed,
                 fmt::format("every captured step of session {} failed its live checks ({}): "
                             "nothing is left to fit; redo them (run --redo STEP)",
                             session.dir(), joined(failed))};
  if (captured.empty())
    return bad_input("session " + session.dir() + " has no captured steps to fit");
  FitOptions options = fit_options_for(plan, captured);
  options.method = method;
  options.loss = loss;
  options.failed_steps = failed;
  options.precision_fix = precision_fix_for(session.data());
  auto report = fit_calibration(
      make_observations(captured, plan.fit.use_static, plan.fit.use_static_windows), options);
  if (!report && !failed.empty() && report.error().code == ErrorCode::kUnidentified)
    return Error{ErrorCode::kChecksFailed,
                 fmt::format("without the steps that failed their live checks ({}): {}",
                             joined(failed), report.error().message)};
  if (!report) return report.error();
  SessionData& data = session.data();
  data.fit = *report;
  data.fit_problem.clear();
  data.updated_at = utc_now_iso8601();
  GYROCAL_TRY(session.save());
  return report;
}

}  // namespace gyrocal
