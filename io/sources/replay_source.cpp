#include "io/sources/replay_source.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

#include "io/logs/log_file.hpp"

namespace gyrocal {

Result<std::unique_ptr<Source>> ReplaySource::open(const SourceSpec& spec) {
  if (spec.address.empty())
    return bad_input("source 'replay' needs a directory: replay:DIR (one <step-id>.csv per step)");
  if (!std::filesystem::is_directory(spec.address))
    return bad_input("source '" + spec.to_string() + "': " + spec.address + " is not a directory");
  auto source = std::unique_ptr<ReplaySource>(new ReplaySource());
  source->spec_ = spec.to_string();
  source->dir_ = spec.address;
  std::string columns, separator;
  for (const auto& [key, value] : spec.options) {
    if (key == "columns" || key == "separator") {
      (key == "columns" ? columns : separator) = value;
      continue;
    }
    if (key == "topic" || key == "accel_topic" || key == "mag_topic") {
      (key == "topic"         ? source->topics_.gyro
       : key == "accel_topic" ? source->topics_.accel
                              : source->topics_.mag) = value;
      continue;
    }
    auto x = spec_number(spec, key, value);
    if (!x) return x.error();
    if (key == "rate_hz")
      source->rate_hz_ = *x;
    else if (key == "full_scale_dps")
      source->full_scale_dps_ = *x;
    else
      return bad_input("source '" + spec.to_string() + "': unknown replay option '" + key +
                       "' (known: rate_hz, full_scale_dps, columns, separator, topic, "
                       "accel_topic, mag_topic, temp_topic)");
  }
  auto map = parse_column_map(columns, separator);
  if (!map) return bad_input("source '" + spec.to_string() + "': " + map.error().message);
  source->columns_ = *map;
  return std::unique_ptr<Source>(std::move(source));
}

namespace {
// What the directory holds instead, for the not-found message: its step files, a few of them.
std::string step_files_in(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    std::string ext = entry.path().extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".csv" || ext == ".mcap" || ext == ".bag" || ext == ".ulg" || ext == ".db3")
      names.push_back(entry.path().filename().string());
  }
  if (names.empty()) return "the directory has no .csv file, nor a log";
  std::sort(names.begin(), names.end());
  std::string list = "the directory has ";
  for (size_t i = 0; i < names.size() && i < 12; ++i) list += (i ? ", " : "") + names[i];
  if (names.size() > 12) list += ", and " + std::to_string(names.size() - 12) + " more";
  return list;
}
}  // namespace

CsvReadOptions ReplaySource::read_options_for(const std::string& source_spec) {
  auto spec = parse_source_spec(source_spec);
  if (!spec || spec->kind != "replay") return {};
  CsvReadOptions o;
  if (const auto it = spec->options.find("rate_hz"); it != spec->options.end()) {
    if (auto x = spec_number(*spec, it->first, it->second); x && *x > 0) o.rate_hz = *x;
  }
  auto value = [&](const char* key) {
    const auto it = spec->options.find(key);
    return it == spec->options.end() ? std::string() : it->second;
  };
  if (auto map = parse_column_map(value("columns"), value("separator"))) o.columns = *map;
  return o;
}

// With a declared rate, files may leave out the t column.
CsvReadOptions ReplaySource::read_options() const {
  CsvReadOptions o;
  if (rate_hz_ > 0) o.rate_hz = rate_hz_;
  o.columns = columns_;
  return o;
}

std::string ReplaySource::step_path(const Step& step) const {
  const std::filesystem::path csv = std::filesystem::path(dir_) / (step.id + ".csv");
  if (std::filesystem::exists(csv)) return csv.string();
  for (const char* ext : {".mcap", ".bag", ".ulg", ".db3", ""}) {
    const std::filesystem::path log = std::filesystem::path(dir_) / (step.id + ext);
    if (std::filesystem::exists(log) && is_log_file(log.string())) return log.string();
  }
  return csv.string();
}

Status ReplaySource::preflight(const Plan& plan) {
  for (const Step& step : plan.steps) {
    const std::string path = step_path(step);
    if (!std::filesystem::exists(path))
      return bad_input(path + ": not found; replay:" + dir_ +
                       " needs one file per step: <step-id>.csv, or a log <step-id>.mcap, .bag, "
                       ".ulg or .db3 (" +
                       step_files_in(dir_) + ")");
    if (is_log_file(path)) continue;  // read whole when its step begins
    auto reader = CsvSampleReader::open(path, read_options());
    if (!reader) return reader.error();
  }
  return ok_status();
}

Status ReplaySource::begin_step(const Plan&, const Step& step) {
  log_.reset();
  reader_.reset();
  read_through_ = false;
  if (const std::string path = step_path(step); is_log_file(path)) {
    auto log = read_log_recording(path, topics_, spec_ + ",");
    if (!log) return log.error();
    log_ = std::move(*log);
    log_cursor_ = 0;
    return ok_status();
  }
  auto reader = CsvSampleReader::open(step_path(step), read_options());
  if (!reader) return reader.error();
  reader_.emplace(std::move(*reader));
  read_through_ = false;
  return ok_status();
}

Result<ReadResult> ReplaySource::read(std::span<Sample> out, std::chrono::milliseconds) {
  // A step's log, read whole: the session writes its samples anew (no recorded_file).
  if (log_) return hand_out_recorded(log_->samples, log_cursor_, log_->samples.size(), out);
  if (!reader_) return ReadResult{.step_ended = true};
  auto n = reader_->read(out);
  if (!n) return n.error();
  if (*n == 0 && reader_->rows() < 2)
    return bad_input(reader_->path() + ": fewer than two data rows after the header");
  if (*n == 0) read_through_ = true;
  return ReadResult{.samples = *n, .step_ended = *n == 0};
}

std::optional<RecordedFile> ReplaySource::recorded_file() const {
  if (!reader_ || !read_through_) return std::nullopt;
  return RecordedFile{.path = reader_->path(),
                      .bytes = reader_->bytes_read(),
                      .xxh3 = reader_->content_hash(),
                      .modified_ns = reader_->modified_ns()};
}

}  // namespace gyrocal
