#include "io/logs/ulog_imu.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <optional>

#include "core/base/units.hpp"

namespace gyrocal {

namespace {

constexpr double kMicroteslaPerGauss = 100;

// A vector group: three fields, or one field of three elements.
struct VectorFields {
  std::array<const ULogField*, 3> axes{};
  bool array = false;
  bool found() const { return axes[0] != nullptr; }
};

VectorFields vector_fields(const ULogFormat& f, const char* array_name) {
  VectorFields v;
  if (array_name) {
    if (const ULogField* a = f.field(array_name); a && a->count >= 3) {
      v.axes = {a, a, a};
      v.array = true;
    }
    return v;
  }
  const ULogField *x = f.field("x"), *y = f.field("y"), *z = f.field("z");
  if (x && y && z) v.axes = {x, y, z};
  return v;
}

// A group's reading in gyrocal's unit, or kNoReading when a value is missing or not finite.
Eigen::Vector3d reading(std::string_view payload, const VectorFields& v, double scale,
                        bool* missing) {
  Eigen::Vector3d out;
  for (size_t a = 0; a < 3; ++a) {
    const std::optional<double> n = ULog::number(payload, *v.axes[a], v.array ? a : 0);
    if (!n || !std::isfinite(*n)) {
      *missing = true;
      return Eigen::Vector3d::Constant(kNoReading);
    }
    out[static_cast<Eigen::Index>(a)] = *n * scale;
  }
  return out;
}

// Each topic's groups: which fields, in which unit.
struct TopicFields {
  VectorFields gyro, accel, mag;
  const ULogField* temp = nullptr;
};

TopicFields fields_of(const ULogFormat& f, const std::string& name) {
  TopicFields t;
  if (name == "sensor_combined") {
    t.gyro = vector_fields(f, "gyro_rad");
    t.accel = vector_fields(f, "accelerometer_m_s2");
    t.mag = vector_fields(f, "magnetometer_ga");  // logs from before 2018 carry it
  } else if (name == "sensor_gyro") {
    t.gyro = vector_fields(f, nullptr);
  } else if (name == "sensor_accel") {
    t.accel = vector_fields(f, nullptr);
  } else if (name == "sensor_mag") {
    t.mag = vector_fields(f, nullptr);
  } else if (name == "vehicle_magnetometer") {
    t.mag = vector_fields(f, "magnetometer_ga");
  }
  if (name == "sensor_gyro" || name == "sensor_accel" || name == "sensor_mag")
    t.temp = f.field("temperature");
  return t;
}

}  // namespace

ImuTopicContent imu_content(const ULog& log, const ULogTopic& topic) {
  const TopicFields t = fields_of(log.format_of(topic), topic.name);
  return {t.gyro.found(), t.accel.found(), t.mag.found(), t.temp != nullptr};
}

Result<TopicRead> visit_ulog_topic(const ULog& log, const ULogTopic& topic, const std::string& path,
                                   const std::function<void(const Sample&)>& visit) {
  const ULogFormat& format = log.format_of(topic);
  const TopicFields t = fields_of(format, topic.name);
  TopicRead out;
  out.content = {t.gyro.found(), t.accel.found(), t.mag.found(), t.temp != nullptr};
  if (!out.content.any())
    return bad_input(
        fmt::format("{}: topic {} is not an IMU topic (sensor_combined, sensor_gyro, sensor_accel, "
                    "sensor_mag, vehicle_magnetometer)",
                    path, topic.label()));
  const ULogField* time = format.field("timestamp_sample");
  if (!time) time = format.field("timestamp");
  if (!time) return bad_input(fmt::format("{}: topic {} has no timestamp", path, topic.label()));
  int64_t missing = 0, untimed = 0;
  for (uint64_t at : topic.messages) {
    const std::string_view payload = log.payload(at, format);
    const std::optional<double> t_us = ULog::number(payload, *time);
    if (!t_us) {
      ++untimed;
      continue;
    }
    Sample s;
    s.t_s = *t_us * 1e-6;
    bool gap = false;
    s.gyro_dps = t.gyro.found() ? reading(payload, t.gyro, kDegPerRad, &gap)
                                : Eigen::Vector3d::Constant(kNoReading);
    s.accel_g = t.accel.found() ? reading(payload, t.accel, 1 / kMps2PerG, &gap)
                                : Eigen::Vector3d::Constant(kNoReading);
    s.mag = t.mag.found() ? reading(payload, t.mag, kMicroteslaPerGauss, &gap)
                          : Eigen::Vector3d::Constant(kNoReading);
    const std::optional<double> temp = t.temp ? ULog::number(payload, *t.temp) : std::nullopt;
    s.temp_c = temp && std::isfinite(*temp) ? *temp : kNoReading;
    missing += gap;
    visit(s);
  }
  if (missing > 0)
    out.notes.push_back(fmt::format("{} of {}'s messages miss a reading (NaN): skipped for it",
                                    missing, topic.label()));
  if (untimed > 0)
    out.notes.push_back(fmt::format("{} of {}'s messages have no time", untimed, topic.label()));
  return out;
}

}  // namespace gyrocal
