#include "io/export/target_calibration.hpp"

namespace gyrocal {

namespace {
void mark(std::vector<std::string>& out, const char* sensor, const SensorTrust& trust) {
  if (trust.trustworthy) return;
  std::string why;
  for (const std::string& r : trust.reasons) why += (why.empty() ? "" : "; ") + r;
  out.push_back(std::string(sensor) + ": NOT trustworthy (exported with --force): " + why);
}
}  // namespace

std::vector<std::string> untrustworthy_marks(const TargetCalibration& c) {
  std::vector<std::string> out;
  mark(out, "gyro", c.gyro.trust);
  if (c.accel) mark(out, "accelerometer", c.accel->trust);
  if (c.mag) mark(out, "magnetometer", c.mag->trust);
  return out;
}

}  // namespace gyrocal
