#include "app/export.hpp"

#include "app/noise_analysis.hpp"
#include "app/procedure.hpp"
#include "io/formats/c_header.hpp"
#include "io/formats/fit_json.hpp"
#include "io/formats/json_text.hpp"

namespace gyrocal {

Result<std::string> export_text(const SessionStore& session, const std::string& format) {
  auto fit = fit_from_json(session.data().fit);
  if (!fit) return fit.error();
  if (format == "json") return json_text(fit->json);
  const SessionData& d = session.data();
  HeaderInfo info{
      utc_now_iso8601(), GYROCAL_VERSION,
      d.source_spec,     d.plan.name + " (" + std::to_string(d.plan.steps.size()) + " steps)",
      session.dir(),     {}};
  // The noise figures of the session's still records, when it has any long enough to tell.
  for (size_t i = 0; i < d.steps.size(); ++i) {
    const StepRecord& r = d.steps[i];
    if (d.plan.steps[i].role != StepRole::kStatic || r.status == StepStatus::kPending ||
        r.capture.duration_s < 60)
      continue;
    auto noise = analyse_noise_file(session.path_of(r.raw_file), std::nullopt, "octave");
    if (!noise) return noise.error();
    for (const auto& line : noise_summary_lines(*noise)) info.noise.push_back(line);
  }
  return render_c_header(*fit, info);
}

}  // namespace gyrocal
