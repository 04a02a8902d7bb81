// A session directory (docs/session.md):
//   DIR/session.json        versioned: plan, source, device, per-step summaries and status, fit
//   DIR/steps/<id>.csv      each done step's raw samples (the replay format)
// session.json is rewritten atomically after every change, and a step's samples are committed
// before the step is marked done: a crash or kill -9 loses at most the step in progress.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/checks/capture_stats.hpp"
#include "core/checks/reference_rate.hpp"
#include "core/checks/static_window.hpp"
#include "core/checks/step_monitor.hpp"
#include "core/fit/fit.hpp"
#include "core/model/plan.hpp"
#include "io/files/atomic_file.hpp"

namespace gyrocal {

// 2: the stored fit carries the verdict's precision (docs/session.md); a version-1 session's fit
// is dropped on reading, to be fitted again from its steps.
inline constexpr int kSessionVersion = 2;

enum class StepStatus { kPending, kDone, kFailed };
const char* to_string(StepStatus status);

struct StepRecord {
  explicit StepRecord(std::string step_id = {}) : id(std::move(step_id)) {}

  std::string id;
  StepStatus status = StepStatus::kPending;
  CaptureSummary capture;
  ReferenceRate reference;
  std::optional<MagnetometerRate> magnetometer;
  std::string magnetometer_note;          // why no magnetometer rate, when there is none
  std::vector<std::string> source_notes;  // what the source noticed in the data (Source)
  std::string raw_file;                   // relative to the session directory
  std::optional<uint64_t> raw_xxh3;       // its content hash (none in older sessions)
  std::optional<KeptAs> raw_kept;         // how a recorded file was kept; none: written
  std::string captured_at;
  std::optional<StepChecks> checks;
  // The accelerometer's mean with the cube still and the platter stopped (none without an
  // accelerometer, or a window too short), and the magnetometer's readings for the iron fit
  // (a rotating step's, every so many, core/checks/mag_trace.hpp).
  std::optional<StaticWindow> static_window;
  std::vector<Eigen::Vector3d> mag_readings;
};

// Steps the plan advisor added to a session's plan at the bench (run --complete, the wizard's
// `c`): when, which, and why; the plan the session was made with is the plan without them.
struct PlanExtension {
  std::string at;
  std::vector<std::string> step_ids;
  std::string why;
};

struct SessionData {
  int version = kSessionVersion;
  std::string gyrocal_version;
  std::string created_at, updated_at;
  Plan plan;
  std::string source_spec;
  nlohmann::json device = nlohmann::json::object();  // rate_hz, channels, full_scale_dps
  std::optional<double> operator_rpm;                // --rpm given when the session was made
  std::vector<StepRecord> steps;                     // one per plan step, in plan order
  std::vector<PlanExtension> plan_extensions;        // steps added at the bench, in order
  std::optional<FitReport> fit;                      // none until fitted
  std::string fit_problem;  // why a stored fit was not read (older, damaged), when it was not

  StepRecord* find(const std::string& id);
  // The plan as the session was made, without the steps added since.
  Plan original_plan() const;
};

class SessionStore {
 public:
  static bool exists(const std::string& dir);
  static Result<SessionStore> create(const std::string& dir, SessionData data);
  static Result<SessionStore> open(const std::string& dir);

  Status save();
  SessionData& data() { return data_; }
  const SessionData& data() const { return data_; }
  const std::string& dir() const { return dir_; }
  std::string path_of(const std::string& relative) const;
  std::string raw_file_for(const std::string& step_id) const { return "steps/" + step_id + ".csv"; }

 private:
  std::string dir_;
  SessionData data_;
};

// Why a captured step's raw file no longer holds the bytes it was measured from (its hash
// differs, or it cannot be read), or nothing; sessions without hashes are taken as they are.
std::optional<std::string> raw_file_problem(const SessionStore& store, const StepRecord& record);
// What a step's raw file whose hash is now `hash_now` and not the record's has become.
std::string raw_file_changed(const StepRecord& record, uint64_t hash_now);

nlohmann::json to_json(const CaptureSummary& c);
nlohmann::json to_json(const ReferenceRate& r);
nlohmann::json to_json(const StepChecks& c);

}  // namespace gyrocal
