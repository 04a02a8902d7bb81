// Source `hid:VID:PID[:SERIAL]` or `hid:PATH`: an IMU on USB HID, read through hidapi. A device
// that follows the HID Sensor usage tables is decoded from its own report descriptor; a
// vendor-defined one (a raw-HID firmware) from a layout file (`layout=FILE.toml`). On opening,
// the sensors are switched to "all events" and full power, the report interval is set when
// `interval_ms` asks, and reports are read until a gyro sample arrives. Timestamps are the
// host's monotonic clock when each report arrived.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "io/hid/hid_layout.hpp"
#include "io/hid/hid_transport.hpp"
#include "io/sources/source.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

class HidSource final : public Source {
 public:
  // Opens the device through hidapi.
  static Result<std::unique_ptr<Source>> open(const SourceSpec& spec);
  // Opens on any transport (the tests' scripted device).
  static Result<std::unique_ptr<HidSource>> open_on(std::unique_ptr<hid::Transport> device,
                                                    const SourceSpec& spec);

  std::string spec() const override { return spec_; }
  Status preflight(const Plan&) override { return ok_status(); }
  Status begin_step(const Plan& plan, const Step& step) override;
  Result<ReadResult> read(std::span<Sample> out, std::chrono::milliseconds timeout) override;
  void close() override { device_.reset(); }
  Channels channels() const override { return channels_; }
  double nominal_rate_hz() const override { return rate_hz_; }
  double full_scale_dps() const override { return full_scale_dps_; }
  SourceTraits traits() const override { return {.live = true, .stall_s = stall_s_}; }
  std::vector<std::string> step_notes() const override;
  std::string identity() const override;

  const hid::Layout& layout() const { return decoder_.layout(); }

 private:
  HidSource(std::string spec, std::unique_ptr<hid::Transport> device, hid::Layout layout);
  Status switch_on(const hid::ReportDescriptor& descriptor, std::optional<double> interval_ms);
  Status warm_up();
  // One report into the decoder; true when it gave a sample (appended to `out`).
  Result<bool> read_one(int timeout_ms, Sample& out);

  std::string spec_;
  std::unique_ptr<hid::Transport> device_;
  hid::ReportDecoder decoder_;
  Channels channels_;
  std::vector<Sample> early_;  // from the warm-up, handed out first
  std::vector<uint8_t> buffer_ = std::vector<uint8_t>(4096);
  double rate_hz_ = 0, full_scale_dps_ = 2000;
  double stall_s_ = 0;  // SourceTraits::stall_s
  std::chrono::steady_clock::time_point opened_ = std::chrono::steady_clock::now();
  int64_t bad_reports_ = 0;
  std::string first_bad_;
  std::vector<std::string> open_notes_;
  std::string identity_;  // read when opened: the device may be gone when it is asked for
};

}  // namespace gyrocal
