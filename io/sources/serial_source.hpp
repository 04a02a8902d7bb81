// Source `serial:PATH[@BAUD][,format=NAME][,...]`: an IMU that prints lines on a serial port
// (a USB CDC-ACM or FTDI adapter), read through libserialport (a pty through termios:
// serial_port.hpp) and parsed by a line format (io/serial/line_format.hpp). Timestamps are the
// device's when its lines carry `t`, else the host's monotonic clock when each line arrived;
// the step's notes say which.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "io/serial/line_format.hpp"
#include "io/serial/serial_port.hpp"
#include "io/sources/source.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

class SerialSource final : public Source {
 public:
  static Result<std::unique_ptr<Source>> open(const SourceSpec& spec);
  ~SerialSource() override;

  std::string spec() const override { return spec_; }
  Status preflight(const Plan&) override { return ok_status(); }
  Status begin_step(const Plan& plan, const Step& step) override;
  Result<ReadResult> read(std::span<Sample> out, std::chrono::milliseconds timeout) override;
  void close() override;
  Channels channels() const override { return parser_.channels(); }
  double nominal_rate_hz() const override { return rate_hz_; }
  double full_scale_dps() const override { return full_scale_dps_; }
  SourceTraits traits() const override { return {.live = true, .stall_s = stall_s_}; }
  std::vector<std::string> step_notes() const override;
  std::string identity() const override { return identity_; }

 private:
  SerialSource(std::string spec, std::string path, LineFormat format);
  // Reads what has arrived (waiting up to `timeout` for the first byte) and parses whole
  // lines into `out` from `filled` on; returns the new fill.
  Result<size_t> pump(std::span<Sample> out, size_t filled, std::chrono::milliseconds timeout);
  Status warm_up();
  void stamp_host_time(double t_arrival);

  static std::string usb_identity(const std::string& path);

  std::string spec_, path_;
  std::string identity_;
  std::unique_ptr<SerialPort> port_;
  LineParser parser_;
  std::string pending_;  // bytes after the last end of line
  // The port was opened or flushed, so the stream starts wherever the device was in its line:
  // the bytes up to the first end of line are the rest of a line, dropped unread. (Cut inside
  // its first field, "502.4400,…" would read as a whole sample at t = 4400.)
  bool mid_line_ = true;
  std::vector<Sample> early_;            // parsed but not yet handed out (warm-up, a full buffer)
  std::vector<Sample> chunk_;            // the lines of one read, before their timestamps
  double period_s_ = 0, last_t_s_ = -1;  // the host clock's line spacing
  double rate_hz_ = 0, full_scale_dps_ = 2000;
  double stall_s_ = 0;  // SourceTraits::stall_s
  std::chrono::steady_clock::time_point opened_ = std::chrono::steady_clock::now();
  int64_t unreadable_ = 0;
  std::string first_unreadable_;
  bool device_time_ = false;
};

}  // namespace gyrocal
