#include "io/session/session_store.hpp"

#include "io/session/fit_record.hpp"

#include <fmt/format.h>

#include <charconv>
#include <filesystem>
#include <span>

#include "core/base/units.hpp"
#include "io/files/atomic_file.hpp"
#include "io/files/content_hash.hpp"
#include "io/formats/json_eigen.hpp"
#include "io/formats/json_text.hpp"
#include "io/formats/plan_file.hpp"

namespace gyrocal {

using nlohmann::json;

const char* to_string(StepStatus status) {
  switch (status) {
    case StepStatus::kPending:
      return "pending";
    case StepStatus::kDone:
      return "done";
    case StepStatus::kFailed:
      return "failed";
  }
  return "pending";
}

StepRecord* SessionData::find(const std::string& id) {
  for (auto& s : steps)
    if (s.id == id) return &s;
  return nullptr;
}

Plan SessionData::original_plan() const {
  Plan original = plan;
  for (const PlanExtension& e : plan_extensions)
    for (const std::string& id : e.step_ids)
      std::erase_if(original.steps, [&](const Step& s) { return s.id == id; });
  return original;
}

namespace {

const auto& vec = json_vec3;

Eigen::Vector3d vec_from(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

CaptureSummary capture_from(const json& j) {
  CaptureSummary c;
  c.n = j.at("n").get<int64_t>();
  c.duration_s = j.at("duration_s").get<double>();
  c.rate_hz = j.at("rate_hz").get<double>();
  c.gaps = j.at("gaps").get<int64_t>();
  c.mean_dps = vec_from(j.at("mean_dps"));
  c.std_dps = vec_from(j.at("std_dps"));
  c.sem_dps = vec_from(j.at("sem_dps"));
  for (int i = 0; i < 3; ++i) c.saturated[i] = j.at("saturated").at(i).get<int64_t>();
  if (j.contains("temp_mean_c") && !j["temp_mean_c"].is_null())
    c.temp_mean_c = j["temp_mean_c"].get<double>();
  if (j.contains("trimmed_to_s") && !j["trimmed_to_s"].is_null())
    c.trimmed_to_s = j["trimmed_to_s"].get<double>();
  if (j.contains("clock_start_s") && !j["clock_start_s"].is_null())
    c.clock_start_s = j["clock_start_s"].get<double>();
  if (j.contains("accel_mean_g") && !j["accel_mean_g"].is_null())
    c.accel_mean_g = vec_from(j["accel_mean_g"]);
  if (j.contains("line_leak_dps") && !j["line_leak_dps"].is_null())
    c.line_leak_dps = vec_from(j["line_leak_dps"]);
  return c;
}

// A session's own paths are relative and stay below it: a session.json from elsewhere is data,
// and may not make gyrocal read (and quote) a file outside it.
bool is_inside_session(const std::string& relative) {
  if (relative.empty()) return true;
  const std::filesystem::path p(relative);
  if (p.is_absolute() || relative.find('\0') != std::string::npos) return false;
  for (const auto& part : p)
    if (part == "..") return false;
  return true;
}

// A name from a stored file, one of `names`, else an error that names what was found and what
// is allowed: a damaged or foreign session is refused, never read as a default.
template <class E>
E enum_from(const json& j, const char* what, std::span<const std::pair<const char*, E>> names) {
  const std::string s = j.get<std::string>();
  std::string allowed;
  for (const auto& [name, value] : names) {
    if (s == name) return value;
    allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  }
  throw json::other_error::create(501, std::string(what) + " '" + s + "' is not one of " + allowed,
                                  &j);
}

template <class E>
E enum_from(const json& j, const char* what,
            std::initializer_list<std::pair<const char*, E>> names) {
  return enum_from(j, what,
                   std::span<const std::pair<const char*, E>>(names.begin(), names.size()));
}

// The same for an enum written with its own to_string: one spelling of each name.
template <class E>
E enum_named(const json& j, const char* what, std::initializer_list<E> values) {
  std::vector<std::pair<const char*, E>> names;
  for (const E value : values) names.emplace_back(to_string(value), value);
  return enum_from(j, what, std::span<const std::pair<const char*, E>>(names));
}

RateSource rate_source_from(const json& j) {
  return enum_named(j, "reference source",
                    {RateSource::kMagnetometer, RateSource::kOperator, RateSource::kNominal});
}

StepStatus status_from(const json& j) {
  return enum_named(j, "step status",
                    {StepStatus::kDone, StepStatus::kFailed, StepStatus::kPending});
}

json to_json_step(const StepRecord& s) {
  json j = {{"id", s.id}, {"status", to_string(s.status)}};
  if (s.status == StepStatus::kPending) return j;
  j["capture"] = to_json(s.capture);
  j["reference"] = to_json(s.reference);
  if (s.magnetometer)
    j["magnetometer"] = {{"rate_about_up_dps", s.magnetometer->rate_about_up_dps},
                         {"std_dps", s.magnetometer->std_dps},
                         {"circle_radius", s.magnetometer->circle_radius},
                         {"noise", s.magnetometer->noise},
                         {"turns", s.magnetometer->turns}};
  if (!s.magnetometer_note.empty()) j["magnetometer_note"] = s.magnetometer_note;
  if (!s.source_notes.empty()) j["source_notes"] = s.source_notes;
  j["raw_file"] = s.raw_file;
  if (s.raw_xxh3) j["raw_xxh3"] = hash_hex(*s.raw_xxh3);
  j["raw_kept"] = s.raw_kept ? to_string(*s.raw_kept) : "written";
  j["captured_at"] = s.captured_at;
  if (s.checks) j["checks"] = to_json(*s.checks);
  if (const auto& w = s.static_window)
    j["static_window"] = {
        {"n", w->n},
        {"duration_s", w->duration_s},
        {"t_s", w->t_s},
        {"accel_mean_g", vec(w->accel_mean_g)},
        {"accel_sem_g", vec(w->accel_sem_g)},
        {"gyro_mean_dps", vec(w->gyro_mean_dps)},
        {"gyro_sem_dps", vec(w->gyro_sem_dps)},
        {"mag_std", vec(w->mag_std)},
        {"temp_c", w->temp_c ? json(*w->temp_c) : json(nullptr)},
        {"clock_start_s", w->clock_start_s ? json(*w->clock_start_s) : json(nullptr)},
        {"accel_noise_g", w->accel_noise_g},
        {"accel_motion_g", w->accel_motion_g}};
  if (!s.mag_readings.empty()) {
    json readings = json::array();
    for (const Eigen::Vector3d& m : s.mag_readings) readings.push_back(vec(m));
    j["mag_readings"] = std::move(readings);
  }
  return j;
}

CheckStatus check_status_from(const json& j) {
  return enum_named(
      j, "check status",
      {CheckStatus::kPass, CheckStatus::kWarn, CheckStatus::kFail, CheckStatus::kNotApplicable});
}

CheckResult check_from(const json& j) {
  CheckResult r;
  r.status = check_status_from(j.at("status"));
  r.value = j.at("value").is_null() ? 0.0 : j.at("value").get<double>();
  r.threshold = j.at("threshold").is_null() ? 0.0 : j.at("threshold").get<double>();
  r.reason = j.at("reason").get<std::string>();
  return r;
}

StepChecks checks_from(const json& j) {
  StepChecks c;
  c.rpm = check_from(j.at("rpm"));
  c.oscillation = check_from(j.at("oscillation"));
  c.resolution = check_from(j.at("resolution"));
  c.pose = check_from(j.at("pose"));
  if (j.contains("stillness"))
    c.stillness = check_from(j.at("stillness"));
  else  // a session from before the check was stored
    c.stillness.reason = "not recorded with the step";
  for (const auto& l : j.at("oscillation").at("lines")) {
    SpectralLine line;
    line.axis = enum_from<int>(l.at("axis"), "line axis", {{"x", 0}, {"y", 1}, {"z", 2}});
    line.hz = l.at("hz").get<double>();
    line.amplitude_dps = l.at("amplitude_dps").get<double>();
    const auto kind = l.at("kind").get<std::string>();
    if (!set_kind_from_name(line, kind))
      throw json::other_error::create(
          501, "line kind '" + kind + "' is not line, platter or platter harmonic 2 to 8", &l);
    c.lines.push_back(line);
  }
  c.step_dps = vec_from(j.at("resolution").at("step_dps"));
  c.settled_after_s = j.value("settled_after_s", 0.0);
  return c;
}

StepRecord step_from(const json& j) {
  StepRecord s;
  s.id = j.at("id").get<std::string>();
  s.status = status_from(j.at("status"));
  if (s.status == StepStatus::kPending) return s;
  s.capture = capture_from(j.at("capture"));
  const json& r = j.at("reference");
  s.reference.rate_about_up_dps = r.at("rate_about_up_dps").get<double>();
  s.reference.std_dps = r.at("std_dps").get<double>();
  s.reference.source = rate_source_from(r.at("source"));
  if (j.contains("magnetometer")) {
    const json& m = j["magnetometer"];
    s.magnetometer =
        MagnetometerRate{m.at("rate_about_up_dps").get<double>(), m.at("std_dps").get<double>(),
                         m.at("circle_radius").get<double>(), m.at("noise").get<double>(),
                         m.at("turns").get<double>()};
  }
  s.magnetometer_note = j.value("magnetometer_note", "");
  s.source_notes = j.value("source_notes", std::vector<std::string>{});
  s.raw_file = j.value("raw_file", "");
  if (!is_inside_session(s.raw_file))
    throw json::other_error::create(
        501,
        "step " + s.id + ": raw_file '" + s.raw_file +
            "' is not a path inside the session directory (an absolute path, or one with ..)",
        &j);
  if (j.contains("raw_xxh3")) {
    const std::string hex = j.at("raw_xxh3").get<std::string>();
    uint64_t hash = 0;
    const auto [end, ec] = std::from_chars(hex.data(), hex.data() + hex.size(), hash, 16);
    if (ec != std::errc() || end != hex.data() + hex.size() || hex.size() != 16)
      throw json::other_error::create(
          501, "step " + s.id + ": raw_xxh3 '" + hex + "' is not sixteen hex digits", &j);
    s.raw_xxh3 = hash;
  }
  if (j.contains("raw_kept"))
    s.raw_kept =
        enum_from<std::optional<KeptAs>>(j.at("raw_kept"), "raw_kept",
                                         {{"written", std::nullopt},
                                          {to_string(KeptAs::kHardLink), KeptAs::kHardLink},
                                          {to_string(KeptAs::kReflink), KeptAs::kReflink},
                                          {to_string(KeptAs::kCopy), KeptAs::kCopy}});
  s.captured_at = j.value("captured_at", "");
  if (j.contains("checks")) s.checks = checks_from(j["checks"]);
  if (j.contains("static_window")) {
    const json& w = j["static_window"];
    StaticWindow window;
    window.n = w.at("n").get<int64_t>();
    window.duration_s = w.at("duration_s").get<double>();
    window.t_s = w.value("t_s", 0.0);
    window.accel_mean_g = vec_from(w.at("accel_mean_g"));
    window.accel_sem_g = vec_from(w.at("accel_sem_g"));
    window.gyro_mean_dps = vec_from(w.at("gyro_mean_dps"));
    if (w.contains("gyro_sem_dps")) window.gyro_sem_dps = vec_from(w.at("gyro_sem_dps"));
    if (w.contains("mag_std")) window.mag_std = vec_from(w.at("mag_std"));
    if (w.contains("temp_c") && !w["temp_c"].is_null()) window.temp_c = w["temp_c"].get<double>();
    if (w.contains("clock_start_s") && !w["clock_start_s"].is_null())
      window.clock_start_s = w["clock_start_s"].get<double>();
    window.accel_noise_g = w.value("accel_noise_g", 0.0);
    window.accel_motion_g = w.value("accel_motion_g", 0.0);
    s.static_window = window;
  }
  if (j.contains("mag_readings"))
    for (const json& m : j.at("mag_readings")) s.mag_readings.push_back(vec_from(m));
  return s;
}

// A raw file that is a symbolic link (or lies below one) leading out of the session.
Status raw_files_stay_inside(const std::string& dir, const std::vector<StepRecord>& steps) {
  std::error_code ec;
  const std::filesystem::path root = std::filesystem::weakly_canonical(dir, ec);
  if (ec) return ok_status();  // nothing to resolve against: the reads will say what is wrong
  for (const StepRecord& r : steps) {
    if (r.raw_file.empty()) continue;
    const std::filesystem::path real =
        std::filesystem::weakly_canonical(std::filesystem::path(dir) / r.raw_file, ec);
    if (ec) continue;
    const std::filesystem::path inside = real.lexically_relative(root);
    if (inside.empty() || *inside.begin() == "..")
      return bad_input("step " + r.id + ": raw_file '" + r.raw_file + "' leads to " +
                       real.string() +
                       ", outside the session directory (a symbolic link): refused; a session's "
                       "files stay inside it");
  }
  return ok_status();
}

}  // namespace

json to_json(const CaptureSummary& c) {
  json j = {{"n", c.n},
            {"duration_s", c.duration_s},
            {"rate_hz", c.rate_hz},
            {"gaps", c.gaps},
            {"mean_dps", vec(c.mean_dps)},
            {"std_dps", vec(c.std_dps)},
            {"sem_dps", vec(c.sem_dps)},
            {"saturated", json::array({c.saturated[0], c.saturated[1], c.saturated[2]})},
            {"temp_mean_c", c.temp_mean_c ? json(*c.temp_mean_c) : json(nullptr)},
            {"accel_mean_g", c.accel_mean_g ? vec(*c.accel_mean_g) : json(nullptr)},
            {"trimmed_to_s", c.trimmed_to_s ? json(*c.trimmed_to_s) : json(nullptr)},
            {"line_leak_dps", c.line_leak_dps ? vec(*c.line_leak_dps) : json(nullptr)},
            {"clock_start_s", c.clock_start_s ? json(*c.clock_start_s) : json(nullptr)}};
  return j;
}

json to_json(const StepChecks& c) {
  auto one = [](const CheckResult& r) {
    return json{
        {"status", to_string(r.status)},
        {"value", r.status == CheckStatus::kNotApplicable ? json(nullptr) : json(r.value)},
        {"threshold", r.status == CheckStatus::kNotApplicable ? json(nullptr) : json(r.threshold)},
        {"reason", r.reason}};
  };
  json j = {{"rpm", one(c.rpm)},
            {"oscillation", one(c.oscillation)},
            {"resolution", one(c.resolution)},
            {"pose", one(c.pose)},
            {"stillness", one(c.stillness)},
            {"settled_after_s", c.settled_after_s}};
  j["oscillation"]["lines"] = json::array();
  for (const SpectralLine& l : c.lines)
    j["oscillation"]["lines"].push_back({{"axis", std::string(kAxisNames[l.axis])},
                                         {"hz", l.hz},
                                         {"rpm", l.hz * kRpmPerHz},
                                         {"amplitude_dps", l.amplitude_dps},
                                         {"kind", kind_name(l)}});
  j["resolution"]["step_dps"] = vec(c.step_dps);
  return j;
}

json to_json(const ReferenceRate& r) {
  return {{"rate_about_up_dps", r.rate_about_up_dps},
          {"std_dps", r.std_dps},
          {"rpm", r.rpm()},
          {"source", to_string(r.source)}};
}

bool SessionStore::exists(const std::string& dir) {
  return std::filesystem::exists(std::filesystem::path(dir) / "session.json");
}

std::string SessionStore::path_of(const std::string& relative) const {
  return (std::filesystem::path(dir_) / relative).string();
}

Result<SessionStore> SessionStore::create(const std::string& dir, SessionData data) {
  GYROCAL_TRY(make_directories((std::filesystem::path(dir) / "steps").string()));
  SessionStore store;
  store.dir_ = dir;
  store.data_ = std::move(data);
  if (store.data_.steps.empty())
    for (const Step& step : store.data_.plan.steps) store.data_.steps.emplace_back(step.id);
  GYROCAL_TRY(store.save());
  return store;
}

Status SessionStore::save() {
  json j;
  j["format"] = "gyrocal-session";
  j["version"] = data_.version;
  j["gyrocal_version"] = data_.gyrocal_version;
  j["created_at"] = data_.created_at;
  j["updated_at"] = data_.updated_at;
  j["plan"] = {{"name", data_.plan.name}, {"toml", plan_to_toml(data_.plan)}};
  j["source"] = data_.source_spec;  // not UTF-8: shown with U+FFFD, kept exactly in hex
  if (!is_utf8(data_.source_spec)) j["source_bytes_hex"] = to_hex(data_.source_spec);
  j["device"] = data_.device;
  j["operator_rpm"] = data_.operator_rpm ? json(*data_.operator_rpm) : json(nullptr);
  j["steps"] = json::array();
  for (const auto& s : data_.steps) j["steps"].push_back(to_json_step(s));
  j["plan_extensions"] = json::array();
  for (const PlanExtension& e : data_.plan_extensions)
    j["plan_extensions"].push_back({{"at", e.at}, {"steps", e.step_ids}, {"why", e.why}});
  j["fit"] = data_.fit ? fit_to_json(*data_.fit, data_) : json(nullptr);
  return write_file_atomic(path_of("session.json"), json_text(j));
}

namespace {

// The stored fit, typed; one that cannot be read is left out with the reason, since the steps
// it came from can be fitted again (`gyrocal fit`).
void read_stored_fit(const json& fit, int version, SessionData& d) {
  if (fit.is_null()) return;
  if (version < 2) {
    d.fit_problem = fmt::format(
        "its fit was stored by an older gyrocal (session version {}, before the precision verdict)",
        version);
    return;
  }
  auto read = fit_from_json(fit);
  if (read)
    d.fit = std::move(*read);
  else
    d.fit_problem = "its stored fit is damaged: " + read.error().message;
}

}  // namespace

Result<SessionStore> SessionStore::open(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "session.json").string();
  auto text = read_file(path);
  if (!text)
    return bad_input("session " + dir + ": no session.json (" + text.error().message + ")");
  SessionStore store;
  store.dir_ = dir;
  try {
    const json j = json::parse(*text);
    if (j.value("format", "") != "gyrocal-session")
      return bad_input(path + ": not a gyrocal session file");
    const int version = j.at("version").get<int>();
    if (version > kSessionVersion)
      return bad_input(path + ": session version " + std::to_string(version) +
                       " is newer than this gyrocal reads (" + std::to_string(kSessionVersion) +
                       "); update gyrocal");
    SessionData& d = store.data_;
    d.version = version;
    d.gyrocal_version = j.value("gyrocal_version", "");
    d.created_at = j.value("created_at", "");
    d.updated_at = j.value("updated_at", "");
    auto plan = parse_plan(j.at("plan").at("toml").get<std::string>(), path + " (plan)");
    if (!plan) return plan.error();
    d.plan = *plan;
    d.source_spec = j.contains("source_bytes_hex")
                        ? from_hex(j.at("source_bytes_hex").get<std::string>())
                        : j.at("source").get<std::string>();
    d.device = j.value("device", json::object());
    if (j.contains("operator_rpm") && !j["operator_rpm"].is_null())
      d.operator_rpm = j["operator_rpm"].get<double>();
    for (const auto& s : j.at("steps")) d.steps.push_back(step_from(s));
    for (const auto& e : j.value("plan_extensions", json::array())) {
      PlanExtension x{e.at("at").get<std::string>(), e.at("steps").get<std::vector<std::string>>(),
                      e.at("why").get<std::string>()};
      for (const std::string& id : x.step_ids)
        if (!d.plan.find_step(id))
          return bad_input(path + ": plan_extensions names step '" + id +
                           "', which is not in the session's plan");
      d.plan_extensions.push_back(std::move(x));
    }
    read_stored_fit(j.value("fit", json()), version, d);
    d.version = kSessionVersion;  // written back in this version's format
    if (d.steps.size() != d.plan.steps.size())
      return bad_input(path + ": the steps do not match the session's plan");
    for (size_t i = 0; i < d.steps.size(); ++i)
      if (d.steps[i].id != d.plan.steps[i].id)
        return bad_input(path + ": step '" + d.steps[i].id + "' is not in the plan");
    Status inside = raw_files_stay_inside(dir, d.steps);
    if (!inside) return bad_input(path + ": " + inside.error().message);
  } catch (const json::exception& e) {
    return bad_input(path + ": damaged session file: " + e.what());
  }
  return store;
}

std::string raw_file_changed(const StepRecord& r, uint64_t hash_now) {
  return fmt::format(
      "step {}: {} no longer holds the samples the step was measured from (its hash is {}, not "
      "{}){}",
      r.id, r.raw_file, hash_hex(hash_now), hash_hex(r.raw_xxh3.value_or(0)),
      r.raw_kept == KeptAs::kHardLink
          ? ": it is a hard link to the replayed file, which has been changed since"
          : "");
}

std::optional<std::string> raw_file_problem(const SessionStore& store, const StepRecord& r) {
  if (r.status == StepStatus::kPending || r.raw_file.empty() || !r.raw_xxh3) return std::nullopt;
  auto hash = hash_file(store.path_of(r.raw_file));
  if (!hash) return "step " + r.id + ": " + hash.error().message;
  if (*hash == *r.raw_xxh3) return std::nullopt;
  return raw_file_changed(r, *hash);
}

}  // namespace gyrocal
