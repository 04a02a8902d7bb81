#include "app/procedure/export.hpp"

#include "app/procedure/procedure.hpp"
#include "io/export/c_header.hpp"
#include "io/export/noise_export.hpp"
#include "io/files/atomic_file.hpp"
#include "io/formats/json_text.hpp"
#include "io/session/fit_record.hpp"
#include "io/session/sensor_inputs.hpp"

namespace gyrocal {

Result<std::string> export_text(const SessionStore& session, const std::string& format,
                                const std::vector<StaticStepNoise>& noise) {
  auto fit = stored_fit(session);
  if (!fit) return fit.error();
  if (format == "json") return json_text(fit_to_json(*fit, session.data()));
  const SessionData& d = session.data();
  HeaderInfo info{utc_now_iso8601(),
                  GYROCAL_VERSION,
                  d.source_spec,
                  d.plan.name + " (" + std::to_string(d.plan.steps.size()) + " steps)",
                  session.dir(),
                  {},
                  {},
                  {}};
  const SensorInputs sensors = sensor_inputs(d);
  info.accel = calibrate_accelerometer(sensors, d.plan);
  info.mag = calibrate_magnetometer(sensors, d.plan);
  for (const StaticStepNoise& step : noise) {
    for (const auto& line : noise_summary_lines(step.report)) info.noise.push_back(line);
    if (step.accel)
      for (const auto& line : noise_summary_lines(*step.accel)) info.noise.push_back(line);
  }
  return render_c_header(*fit, info);
}

Result<std::string> export_text(const SessionStore& session, const std::string& format) {
  if (format == "json") return export_text(session, format, {});
  auto noise = analyse_static_steps(session);
  if (!noise) return noise.error();
  return export_text(session, format, *noise);
}

ExportedFiles export_session_files(const SessionStore& session,
                                   const Result<std::vector<StaticStepNoise>>& noise) {
  ExportedFiles out;
  if (!noise) {
    out.failure = noise.error();
    return out;
  }
  const auto write = [&](const std::string& name, const Result<std::string>& text) -> Status {
    if (!text) return text.error();
    const std::string path = session.dir() + "/" + name;
    GYROCAL_TRY(write_file_atomic(path, *text));
    out.paths.push_back(path);
    return ok_status();
  };
  // The static steps were analysed for the results: not again.
  Status written = write("gyro_cal.json", export_text(session, "json", *noise));
  if (written) written = write("gyro_cal.h", export_text(session, "header", *noise));
  if (written && !noise->empty()) {
    const StaticStepNoise& still = noise->front();
    written =
        write("imu.yaml", kalibr_imu_yaml(still.report, still.accel ? &*still.accel : nullptr));
  }
  if (!written) out.failure = written.error();
  return out;
}

std::optional<std::string> export_question(const FitReport& report) {
  if (report.verdict.accepted) return std::nullopt;
  return "The fit is NOT trustworthy (see the verdict). Export it anyway, marked "
         "GYROCAL_TRUSTWORTHY 0?";
}

}  // namespace gyrocal
