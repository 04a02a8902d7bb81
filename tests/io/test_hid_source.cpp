// The HID source above its transport: a scripted device stands in for hidapi, so the sensor
// switching, the warm-up, draining between steps, unplugging and stalls are tested as they run.
#include <gtest/gtest.h>

#include <chrono>
#include <deque>
#include <map>
#include <thread>

#include "app/procedure/step_capture.hpp"
#include "io/hid/hid_transport.hpp"
#include "io/sources/hid_source.hpp"
#include "io/sources/source_spec.hpp"
#include "tests/support/capture_support.hpp"
#include "tests/support/hid_descriptors.hpp"

namespace gyrocal {
namespace {

struct DeviceLog {
  std::map<uint8_t, std::vector<uint8_t>> features;  // the device's feature reports, by id
  int reads = 0;
};

// Sends a gyrometer report (report id 1, 0.01 °/s) per read while `reports_left` lasts, then
// silence or, with `unplug_after`, a read error.
class ScriptedGyrometer final : public hid::Transport {
 public:
  ScriptedGyrometer(DeviceLog& log, int reports, bool unplug_after = false)
      : log_(log), reports_left_(reports), unplug_after_(unplug_after) {
    log_.features[1] = std::vector<uint8_t>(7, 0);
    log_.features[1][0] = 1;    // feature reports come back with their id first
    log_.features[1][3] = 100;  // a report interval of 100 ms until the host sets one
  }
  Result<size_t> read(std::span<uint8_t> buffer, int timeout_ms) override {
    ++log_.reads;
    if (reports_left_ == 0) {
      if (unplug_after_)
        return Error{ErrorCode::kDevice,
                     "reading the device failed: No such device (unplugged, or the device reset?)"};
      std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return size_t{0};
    }
    --reports_left_;
    // The device sends only when switched on (reporting state byte 1 = all events).
    if (log_.features[1][1] != 1 || log_.features[1][2] != 1) {
      std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return size_t{0};
    }
    const int16_t x = 20000, y = -50, z = static_cast<int16_t>(count_++ % 7);
    const uint8_t r[9] = {1,
                          2,
                          0,
                          static_cast<uint8_t>(x),
                          static_cast<uint8_t>(x >> 8),
                          static_cast<uint8_t>(y),
                          static_cast<uint8_t>(y >> 8),
                          static_cast<uint8_t>(z),
                          static_cast<uint8_t>(z >> 8)};
    std::copy(std::begin(r), std::end(r), buffer.begin());
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    return size_t{9};
  }
  Result<size_t> get_feature(std::span<uint8_t> buffer) override {
    const auto& f = log_.features.at(buffer[0]);
    std::copy(f.begin(), f.end(), buffer.begin());
    return f.size();
  }
  Status send_feature(std::span<const uint8_t> report) override {
    log_.features[report[0]].assign(report.begin(), report.end());
    return ok_status();
  }
  Result<std::vector<uint8_t>> report_descriptor() override {
    return testing::gyrometer_descriptor();
  }
  std::string name() const override { return "scripted gyrometer"; }
  std::string identity() const override { return "16c0:0486:GYRO-0042"; }

 private:
  DeviceLog& log_;
  int reports_left_;
  bool unplug_after_;
  int count_ = 0;
};

Result<std::unique_ptr<HidSource>> open_scripted(DeviceLog& log, int reports,
                                                 const std::string& options = "",
                                                 bool unplug_after = false) {
  auto spec = parse_source_spec("hid:1234:5678" + options);
  EXPECT_TRUE(spec.ok());
  return HidSource::open_on(std::make_unique<ScriptedGyrometer>(log, reports, unplug_after), *spec);
}

TEST(HidSource, SwitchesTheSensorOnSetsItsIntervalAndReadsIt) {
  DeviceLog log;
  auto source = open_scripted(log, 100000, ",interval_ms=5");
  ASSERT_TRUE(source.ok()) << source.error().message;
  // Reporting state and power state: the second selector each; the interval 5 ms, 32 bits.
  EXPECT_EQ(log.features[1][1], 1);
  EXPECT_EQ(log.features[1][2], 1);
  EXPECT_EQ(log.features[1][3], 5);
  EXPECT_NEAR((*source)->nominal_rate_hz(), 200, 1e-9);
  EXPECT_NEAR((*source)->full_scale_dps(), 327.67, 1e-9);
  EXPECT_TRUE((*source)->traits().live);
  // Its serial number names it in the calibration history.
  EXPECT_EQ((*source)->identity(), "hid:16c0:0486:GYRO-0042");
  std::vector<Sample> buffer(32);
  auto r = (*source)->read(buffer, std::chrono::milliseconds(100));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_GT(r->samples, 0u);
  EXPECT_NEAR(buffer[0].gyro_dps.x(), 200.0, 1e-12);
  EXPECT_NEAR(buffer[0].gyro_dps.y(), -0.5, 1e-12);
}

TEST(HidSource, AStepIsCapturedForThePlansDuration) {
  DeviceLog log;
  auto source = open_scripted(log, 1000000);
  ASSERT_TRUE(source.ok()) << source.error().message;
  Plan plan = default_plan();
  plan.steps.resize(1);
  plan.steps[0].duration_s = 0.3;
  auto capture = StepCapture::begin(plan, 0, **source, std::nullopt, "");
  ASSERT_TRUE(capture.ok());
  auto record = capture_to_end(*capture, {});
  ASSERT_TRUE(record.ok()) << record.error().message;
  // The step ends at the first report 0.3 s of host time after its first: the last one kept
  // is within 0.3 s, and (reports coming every fraction of a millisecond, a loaded machine's
  // scheduler pausing the device now and then) not far short of it.
  EXPECT_LT(capture->progress(false).elapsed_s, 0.3);
  EXPECT_GT(capture->progress(false).elapsed_s, 0.2);
  EXPECT_NEAR(record->capture.mean_dps.x(), 200.0, 1e-9);
  ASSERT_FALSE(record->source_notes.empty());
  EXPECT_NE(record->source_notes.back().find("host's monotonic clock"), std::string::npos);
}

TEST(HidSource, AnUnpluggedDeviceFailsTheCaptureWithTheReason) {
  DeviceLog log;
  auto source = open_scripted(log, 5000, "", /*unplug_after=*/true);
  ASSERT_TRUE(source.ok()) << source.error().message;
  auto record = testing::capture_step_to_end(**source, default_plan());
  ASSERT_FALSE(record.ok());
  EXPECT_NE(record.error().message.find("unplugged"), std::string::npos) << record.error().message;
}

TEST(HidSource, ADeviceThatNeverReportsIsRefusedAtOpen) {
  DeviceLog log;
  auto source = open_scripted(log, 0);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.error().message.find("no gyro reading in 2 s"), std::string::npos)
      << source.error().message;
}

}  // namespace
}  // namespace gyrocal
