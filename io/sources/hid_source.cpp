#include "io/sources/hid_source.hpp"

#include <fmt/format.h>

#include <cmath>

#include "io/hid/hex_text.hpp"
#include "io/hid/vendor_layout.hpp"

namespace gyrocal {

HidSource::HidSource(std::string spec, std::unique_ptr<hid::Transport> device, hid::Layout layout)
    : spec_(std::move(spec)), device_(std::move(device)), decoder_(std::move(layout), Channels{}) {
  if (const std::string id = device_->identity(); !id.empty()) identity_ = "hid:" + id;
}

std::string HidSource::identity() const {
  return identity_;
}

Result<std::unique_ptr<Source>> HidSource::open(const SourceSpec& spec) {
  if (spec.address.empty())
    return bad_input(
        "source 'hid' needs a device: hid:VID:PID[:SERIAL] (hid:16c0:0486) or "
        "hid:PATH (hid:/dev/hidraw3); `gyrocal devices` lists them");
  for (const auto& [key, value] : spec.options)
    if (key != "layout" && key != "descriptor" && key != "interval_ms" && key != "stall_s")
      return bad_input(
          fmt::format("source '{}': unknown hid option '{}' (known: layout, "
                      "descriptor, interval_ms, stall_s)",
                      spec.to_string(), key));
  auto device = hid::open_device(spec.address);
  if (!device) return device.error();
  auto source = open_on(std::move(*device), spec);
  if (!source) return source.error();
  return std::unique_ptr<Source>(std::move(*source));
}

Result<std::unique_ptr<HidSource>> HidSource::open_on(std::unique_ptr<hid::Transport> device,
                                                      const SourceSpec& spec) {
  const std::string where = "source '" + spec.to_string() + "'";
  std::optional<double> interval_ms;
  if (const auto it = spec.options.find("interval_ms"); it != spec.options.end()) {
    auto x = spec_number(spec, "interval_ms", it->second);
    if (!x) return x.error();
    if (*x <= 0) return bad_input(where + ": interval_ms must be positive");
    interval_ms = *x;
  }
  auto stall_s = spec_stall_s(spec);
  if (!stall_s) return stall_s.error();
  hid::Layout layout;
  std::optional<hid::ReportDescriptor> descriptor;
  if (const auto it = spec.options.find("layout"); it != spec.options.end()) {
    auto vendor = hid::read_vendor_layout(it->second);
    if (!vendor) return vendor.error();
    layout = std::move(*vendor);
  } else {
    const auto file = spec.options.find("descriptor");
    auto bytes = file != spec.options.end() ? hid::read_descriptor_file(file->second)
                                            : device->report_descriptor();
    if (!bytes) return bytes.error();
    auto parsed = hid::parse_report_descriptor(*bytes);
    if (!parsed) return Error{parsed.error().code, device->name() + ": " + parsed.error().message};
    auto sensor = hid::sensor_layout(*parsed);
    if (!sensor) return Error{sensor.error().code, device->name() + ": " + sensor.error().message};
    layout = std::move(*sensor);
    descriptor = std::move(*parsed);
  }
  auto source =
      std::unique_ptr<HidSource>(new HidSource(spec.to_string(), std::move(device), layout));
  if (layout.full_scale_dps() > 0) source->full_scale_dps_ = layout.full_scale_dps();
  source->stall_s_ = *stall_s;
  if (descriptor) {
    GYROCAL_TRY(source->switch_on(*descriptor, interval_ms));
  } else if (interval_ms) {
    return bad_input(where +
                     ": interval_ms needs a HID Sensor device (a vendor layout has no "
                     "report interval to set)");
  }
  GYROCAL_TRY(source->warm_up());
  return source;
}

// A HID sensor sends nothing until its reporting state is "all events" and its power state
// "full power"; the report interval sets its rate. Each is a field of a feature report, read,
// changed and written back, so the report's other fields keep their values.
Status HidSource::switch_on(const hid::ReportDescriptor& descriptor,
                            std::optional<double> interval_ms) {
  auto set_field = [&](const hid::ReportField& field, int64_t value) -> Status {
    std::vector<uint8_t> report(1 +
                                descriptor.data_bytes(hid::ReportKind::kFeature, field.report_id));
    report[0] = field.report_id;
    auto got = device_->get_feature(report);
    if (!got) return got.error();
    hid::insert_bits(std::span<uint8_t>(report).subspan(1), field.bit_offset, field.bit_size,
                     value);
    return device_->send_feature(report);
  };
  const hid::Layout& layout = decoder_.layout();
  for (const hid::Layout::Switch& s : layout.switches) {
    Status set = set_field(s.field, s.on_value);
    if (!set) open_notes_.push_back("could not switch a sensor on: " + set.error().message);
  }
  for (const hid::ReportField& f : layout.report_intervals) {
    const double per_ms = std::pow(10.0, f.unit_exponent);  // the property's unit is ms
    if (interval_ms) {
      Status set = set_field(f, std::llround(*interval_ms / per_ms));
      if (!set)
        return Error{set.error().code, "setting the report interval: " + set.error().message};
    }
    std::vector<uint8_t> report(1 + descriptor.data_bytes(hid::ReportKind::kFeature, f.report_id));
    report[0] = f.report_id;
    auto got = device_->get_feature(report);
    if (!got) continue;
    const double ms =
        static_cast<double>(hid::extract_bits(std::span<const uint8_t>(report).subspan(1),
                                              f.bit_offset, f.bit_size, f.is_signed())) *
        per_ms;
    if (ms > 0 && rate_hz_ == 0) {
      rate_hz_ = 1000 / ms;
      open_notes_.push_back(fmt::format("report interval {:g} ms ({:g} Hz)", ms, rate_hz_));
    }
  }
  return ok_status();
}

Result<bool> HidSource::read_one(int timeout_ms, Sample& out) {
  if (!device_) return Error{ErrorCode::kDevice, "source '" + spec_ + "' is closed"};
  auto n = device_->read(buffer_, timeout_ms);
  if (!n) return Error{n.error().code, "source '" + spec_ + "': " + n.error().message};
  if (*n == 0) return false;
  const double t =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
  auto sample = decoder_.decode(std::span<const uint8_t>(buffer_.data(), *n), t);
  if (!sample) {
    if (bad_reports_++ == 0) first_bad_ = sample.error().message;
    return false;
  }
  if (!*sample) return false;
  out = **sample;
  return true;
}

// Reads for up to two seconds: the first gyro sample proves the layout, and the channels are
// those seen by then (an accelerometer that never reports is not waited for).
Status HidSource::warm_up() {
  const auto start = std::chrono::steady_clock::now();
  const auto give_up = start + std::chrono::seconds(2);
  Sample s;
  while (std::chrono::steady_clock::now() < give_up) {
    auto got = read_one(100, s);
    if (!got) return got.error();
    if (!*got) continue;
    early_.push_back(s);
    // A little longer, so that the other sensors of a hub have reported once.
    if (std::chrono::steady_clock::now() - start > std::chrono::milliseconds(300)) break;
  }
  if (early_.empty())
    return Error{ErrorCode::kDevice,
                 fmt::format("source '{}': no gyro reading in 2 s{}; a HID sensor may need "
                             "interval_ms=10, a vendor firmware its layout file (docs/devices.md)",
                             spec_,
                             bad_reports_ ? fmt::format(" ({} unreadable reports: {})",
                                                        bad_reports_, first_bad_)
                                          : "")};
  channels_ = decoder_.seen();
  decoder_ = hid::ReportDecoder(decoder_.layout(), channels_);
  return ok_status();
}

Status HidSource::begin_step(const Plan&, const Step&) {
  // What the device buffered while the cube was being placed is not this step's: the
  // operating system keeps a few dozen reports (hidraw 64), so a bounded drain empties it even
  // while the device goes on streaming.
  early_.clear();
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  for (int i = 0; i < 1024 && std::chrono::steady_clock::now() < until; ++i) {
    if (!device_) break;
    auto n = device_->read(buffer_, 0);
    if (!n) return Error{n.error().code, "source '" + spec_ + "': " + n.error().message};
    if (*n == 0) break;
  }
  bad_reports_ = 0;
  first_bad_.clear();
  return ok_status();
}

Result<ReadResult> HidSource::read(std::span<Sample> out, std::chrono::milliseconds timeout) {
  size_t filled = hand_out_held(early_, out);
  // Waits for the first report only; then takes what is already there.
  int wait_ms = filled > 0 ? 0 : static_cast<int>(timeout.count());
  while (filled < out.size()) {
    auto got = read_one(wait_ms, out[filled]);
    if (!got) return got.error();
    if (!*got) {
      if (wait_ms == 0) break;
      wait_ms = 0;  // a report that gave no sample: look at what else is there
      continue;
    }
    ++filled;
    wait_ms = 0;
  }
  return ReadResult{.samples = filled};
}

std::vector<std::string> HidSource::step_notes() const {
  std::vector<std::string> notes = open_notes_;
  notes.push_back("timestamps: the host's monotonic clock when each report arrived");
  if (bad_reports_ > 0)
    notes.push_back(
        fmt::format("{} unreadable report(s) skipped; the first: {}", bad_reports_, first_bad_));
  return notes;
}

}  // namespace gyrocal
