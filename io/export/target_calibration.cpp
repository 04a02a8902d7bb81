#include "io/export/target_calibration.hpp"

#include "core/base/text.hpp"

namespace gyrocal {

namespace {
struct Untrusted {
  std::string sensor, reasons;
};
std::vector<Untrusted> untrusted(const TargetCalibration& c) {
  std::vector<Untrusted> out;
  const auto add = [&](const char* sensor, const SensorTrust& trust) {
    if (!trust.trustworthy) out.push_back({sensor, joined(trust.reasons, "; ")});
  };
  add("gyro", c.gyro.trust);
  if (c.accel) add("accelerometer", c.accel->trust);
  if (c.mag) add("magnetometer", c.mag->trust);
  return out;
}
}  // namespace

std::vector<std::string> untrustworthy_sensors(const TargetCalibration& c) {
  std::vector<std::string> out;
  for (const Untrusted& u : untrusted(c)) out.push_back(u.sensor + ": " + u.reasons);
  return out;
}

std::vector<std::string> untrustworthy_marks(const TargetCalibration& c) {
  std::vector<std::string> out;
  for (const Untrusted& u : untrusted(c))
    out.push_back(u.sensor + ": NOT trustworthy (exported with --force): " + u.reasons);
  return out;
}

std::string provenance_comments(const TargetCalibration& c, const std::vector<std::string>& extra,
                                const std::vector<std::string>& notes) {
  std::string out = "# Session: " + c.session + "\n# Source: " + c.source + "\n";
  for (const std::string& line : extra) out += "# " + line + "\n";
  for (const std::string& line : untrustworthy_marks(c)) out += "# " + line + "\n";
  for (const std::string& line : notes) out += "# " + line + "\n";
  return out;
}

}  // namespace gyrocal
