#include "io/sources/serial_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <filesystem>

namespace gyrocal {

namespace {

constexpr size_t kMaxLine = 4096;  // a longer run without an end of line is not a reading

}  // namespace

SerialSource::SerialSource(std::string spec, std::string path, LineFormat format)
    : spec_(std::move(spec)), path_(std::move(path)), parser_(std::move(format)) {}

SerialSource::~SerialSource() = default;

void SerialSource::close() {
  port_.reset();
}

Result<std::unique_ptr<Source>> SerialSource::open(const SourceSpec& spec) {
  const std::string where = "source '" + spec.to_string() + "'";
  if (spec.address.empty())
    return bad_input(where +
                     ": write serial:PATH[@BAUD][,format=NAME], e.g. "
                     "serial:/dev/ttyUSB0@115200,format=mongoose");
  std::string path = spec.address;
  int baud = 115200;
  if (const size_t at = path.rfind('@'); at != std::string::npos) {
    const std::string text = path.substr(at + 1);
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), baud);
    if (ec != std::errc() || end != text.data() + text.size() || baud <= 0)
      return bad_input(where + ": '" + text +
                       "' after '@' is not a baud rate (115200, 57600, ...)");
    path = path.substr(0, at);
  }
  double rate_hz = 0, full_scale = 2000;
  for (const auto& [key, value] : spec.options) {
    if (key == "format" || key == "stall_s" || is_line_format_option(key)) continue;
    if (key != "rate_hz" && key != "full_scale_dps")
      return bad_input(
          fmt::format("{}: unknown serial option '{}' (known: format, prefix, separator, "
                      "fields, gyro_scale, accel_scale, time_scale, rate_hz, "
                      "full_scale_dps, stall_s)",
                      where, key));
    auto x = spec_number(spec, key, value);
    if (!x) return x.error();
    (key == "rate_hz" ? rate_hz : full_scale) = *x;
  }
  auto stall_s = spec_stall_s(spec);
  if (!stall_s) return stall_s.error();
  const auto format_name = spec.options.count("format") ? spec.options.at("format") : "csv";
  auto format = line_format(format_name, spec.options, where);
  if (!format) return format.error();

  auto source = std::unique_ptr<SerialSource>(new SerialSource(spec.to_string(), path, *format));
  source->rate_hz_ = rate_hz;
  source->full_scale_dps_ = full_scale;
  source->stall_s_ = *stall_s;
  auto port = open_serial_port(path, baud, where);
  if (!port) return port.error();
  source->port_ = std::move(*port);
  source->identity_ = usb_identity(path);
  GYROCAL_TRY(source->warm_up());
  return std::unique_ptr<Source>(std::move(source));
}

// The USB serial number of the adapter behind `path` (a /dev/serial/by-id link resolved), as
// libserialport lists it; empty for a port that is not USB or has none (a pty).
std::string SerialSource::usb_identity(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path real = std::filesystem::canonical(path, ec);
  auto ports = list_serial_ports();
  if (!ports || ec) return {};
  for (const SerialPortInfo& p : *ports) {
    std::error_code ec2;
    if (std::filesystem::canonical(p.path, ec2) != real || ec2) continue;
    if (p.usb_vid < 0 || p.serial.empty()) return {};
    return fmt::format("usb:{:04x}:{:04x}:{}", p.usb_vid, p.usb_pid, p.serial);
  }
  return {};
}

// Reads until the first line that parses: the field order (and so the channels) is then
// known before anything is captured, and a wrong baud rate or format says so at once.
Status SerialSource::warm_up() {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  std::vector<Sample> one(64);
  while (std::chrono::steady_clock::now() < give_up) {
    auto n = pump(one, 0, std::chrono::milliseconds(100));
    if (!n) return n.error();
    if (*n > 0) {
      early_.assign(one.begin(), one.begin() + static_cast<long>(*n));
      return ok_status();
    }
  }
  return Error{
      ErrorCode::kDevice,
      fmt::format("source '{}': no line in the '{}' format within 3 s{}; check the baud "
                  "rate (Mongoose forks use 115200 or 57600) and format= (docs/devices.md)",
                  spec_, parser_.format().name,
                  unreadable_        ? fmt::format(" ({} unreadable, the first: {})", unreadable_,
                                                   first_unreadable_)
                  : pending_.empty() ? " (nothing arrived)"
                                     : "")};
}

Result<size_t> SerialSource::pump(std::span<Sample> out, size_t filled,
                                  std::chrono::milliseconds timeout) {
  char buffer[4096];
  auto got = port_->read(buffer, static_cast<int>(timeout.count()));
  if (!got) return got.error();
  const double t_host =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
  pending_.append(buffer, *got);
  if (mid_line_) {
    const size_t end = pending_.find_first_of("\r\n");
    if (end == std::string::npos) {
      pending_.clear();
      return filled;
    }
    pending_.erase(0, end + 1);
    mid_line_ = false;
  }
  size_t start = 0;
  for (;;) {
    const size_t end = pending_.find_first_of("\r\n", start);
    if (end == std::string::npos) break;
    const std::string_view line(pending_.data() + start, end - start);
    start = end + 1;
    auto parsed = parser_.parse(line);
    if (!parsed) {
      if (unreadable_++ == 0)
        first_unreadable_ = fmt::format("'{}': {}", line.substr(0, 80), parsed.error().message);
      continue;
    }
    if (!*parsed) continue;
    device_time_ = (*parsed)->has_time;
    chunk_.push_back((*parsed)->sample);
  }
  pending_.erase(0, start);
  if (!device_time_) stamp_host_time(t_host);
  for (const Sample& s : chunk_) {
    if (filled < out.size())
      out[filled++] = s;
    else
      early_.push_back(s);  // more lines than room: kept for the next read
  }
  chunk_.clear();
  if (pending_.size() > kMaxLine) {
    if (unreadable_++ == 0)
      first_unreadable_ = fmt::format("{} bytes without an end of line", pending_.size());
    pending_.clear();
  }
  return filled;
}

// Lines arrive in bursts (a USB adapter hands them over every few milliseconds): the last of a
// burst gets the arrival time and the others are spaced before it by the line period (the
// declared rate's, else a running estimate), never before the previous line.
void SerialSource::stamp_host_time(double t_arrival) {
  if (chunk_.empty()) return;
  const double n = static_cast<double>(chunk_.size());
  if (rate_hz_ > 0) {
    period_s_ = 1 / rate_hz_;
  } else if (last_t_s_ >= 0) {
    const double seen = (t_arrival - last_t_s_) / n;
    period_s_ = period_s_ > 0 ? 0.95 * period_s_ + 0.05 * seen : seen;
  }
  for (size_t i = 0; i < chunk_.size(); ++i) {
    double t = t_arrival - (n - 1 - static_cast<double>(i)) * period_s_;
    if (last_t_s_ >= 0) t = std::max(t, last_t_s_ + 1e-6);
    chunk_[i].t_s = t;
    last_t_s_ = t;
  }
}

Status SerialSource::begin_step(const Plan&, const Step&) {
  // What arrived while the cube was being placed is not this step's.
  if (port_) port_->flush_input();
  pending_.clear();
  mid_line_ = true;
  early_.clear();
  unreadable_ = 0;
  first_unreadable_.clear();
  return ok_status();
}

Result<ReadResult> SerialSource::read(std::span<Sample> out, std::chrono::milliseconds timeout) {
  if (!port_) return Error{ErrorCode::kDevice, "source '" + spec_ + "' is closed"};
  size_t filled = hand_out_held(early_, out);
  if (filled == out.size()) return ReadResult{.samples = filled};
  auto n = pump(out, filled, filled > 0 ? std::chrono::milliseconds(0) : timeout);
  if (!n) return n.error();
  return ReadResult{.samples = *n};
}

std::vector<std::string> SerialSource::step_notes() const {
  std::vector<std::string> notes;
  notes.push_back(device_time_ ? "timestamps: the device's t"
                               : "timestamps: the host's monotonic clock when each line arrived "
                                 "(the device sends no t)");
  if (unreadable_ > 0)
    notes.push_back(fmt::format("{} unreadable line(s) skipped; the first: {}", unreadable_,
                                first_unreadable_));
  return notes;
}

}  // namespace gyrocal
