#include "app/procedure/history_changes.hpp"

#include <fmt/format.h>

#include <map>

#include "core/base/text.hpp"

namespace gyrocal {

int CalibrationChanges::moved_count() const {
  int n = 0;
  for (const ChangedParameter& p : parameters) n += p.change.moved;
  return n;
}

CalibrationChanges changes_between(const HistoryEntry& before, const HistoryEntry& now) {
  CalibrationChanges out;
  out.before_id = before.id;
  out.before_utc = before.at_utc;
  std::map<std::pair<std::string, std::string>, const HistoryParameter*> earlier;
  for (const HistoryParameter& p : before.parameters) earlier[{p.sensor, p.name}] = &p;
  std::vector<std::pair<const HistoryParameter*, const HistoryParameter*>> pairs;
  for (const HistoryParameter& p : now.parameters)
    if (const auto it = earlier.find({p.sensor, p.name}); it != earlier.end())
      pairs.emplace_back(it->second, &p);
  out.threshold_z = moved_threshold_z(static_cast<int>(pairs.size()));
  for (const auto& [b, n] : pairs)
    out.parameters.push_back(
        {n->sensor, n->name, n->unit,
         parameter_change(b->value, b->std, n->value, n->std, out.threshold_z)});
  return out;
}

std::string history_text(const std::string& device, const std::vector<HistoryEntry>& entries) {
  std::string s = fmt::format("{}: {} calibration(s)\n", device, entries.size());
  for (const HistoryEntry& e : entries)
    s += fmt::format("  #{}  {}  {}{}  session {}  trustworthy: {}\n", e.id, e.at_utc, e.kind,
                     e.format.empty() ? "" : " " + e.format, e.session,
                     e.sensors_trusted.empty() ? "none" : joined(e.sensors_trusted));
  if (entries.size() < 2) return s;
  const HistoryEntry &before = entries[entries.size() - 2], &now = entries.back();
  const CalibrationChanges c = changes_between(before, now);
  const std::string day = c.before_utc.substr(0, 10);
  s += fmt::format(
      "#{} since #{} ({}): {} of {} parameters moved (a change beyond {:.2f} of its standard "
      "error: 5 % for all {} at once)\n",
      now.id, before.id, c.before_utc, c.moved_count(), c.parameters.size(), c.threshold_z,
      c.parameters.size());
  for (const ChangedParameter& p : c.parameters)
    s += fmt::format("  {} {} {:+.3g} ± {:.2g}{} since {}: {}\n", p.sensor, p.name, p.change.delta,
                     p.change.std, p.unit.empty() ? "" : " " + p.unit, day,
                     p.change.moved ? "moved" : "unchanged");
  return s;
}

}  // namespace gyrocal
