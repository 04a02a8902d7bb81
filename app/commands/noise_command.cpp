#include "app/commands/noise_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "app/exit/exit_code.hpp"
#include "app/procedure/noise_analysis.hpp"
#include "app/report/report_plots.hpp"
#include "core/base/text.hpp"
#include "io/export/noise_export.hpp"
#include "io/files/atomic_file.hpp"
#include "io/formats/column_map.hpp"
#include "io/formats/json_text.hpp"
#include "io/logs/log_file.hpp"
#include "io/report/gnuplot.hpp"

namespace gyrocal {

namespace {

struct NoiseArgs {
  std::string file;
  std::optional<double> rate_hz;
  std::string taus = "octave";
  bool json = false;
  std::string kalibr;
  std::string plot;                // an SVG of the Allan deviation
  std::string columns, separator;  // a log's own column names and units (docs/csv.md)
  bool no_terms = false;
  std::string sensor = "gyro";  // whose columns: gyro or accel
  NoiseSelection selection;     // --from, --to, --allow-motion, --topic
  bool list = false;            // what a log holds, instead of its noise
};

// What gyrocal reads of a topic: "gyro", "accel", "mag", "temp".
std::vector<std::string> reads_of(const ImuTopicContent& c) {
  std::vector<std::string> groups;
  if (c.gyro) groups.push_back("gyro");
  if (c.accel) groups.push_back("accel");
  if (c.mag) groups.push_back("mag");
  if (c.temp) groups.push_back("temp");
  return groups;
}

// `noise FILE --list`: a log's topics, their types, counts and rates, and what gyrocal reads.
int list_topics(const NoiseArgs& args) {
  auto listing = list_log(args.file);
  if (!listing) return fail(listing.error(), args.json);
  if (args.json) {
    nlohmann::json j = {{"file", args.file},
                        {"kind", listing->kind},
                        {"topics", nlohmann::json::array()},
                        {"notes", listing->notes}};
    for (const LogTopicInfo& t : listing->topics) {
      const nlohmann::json reads = reads_of(t.content);
      j["topics"].push_back({{"topic", t.label},
                             {"type", t.type},
                             {"count", t.count},
                             {"rate_hz", t.rate_hz > 0 ? nlohmann::json(t.rate_hz) : nullptr},
                             {"duration_s", t.duration_s},
                             {"reads", reads}});
    }
    std::cout << json_text(j);
    return kExitOk;
  }
  size_t label_width = 5, type_width = 4;
  for (const LogTopicInfo& t : listing->topics) {
    label_width = std::max(label_width, t.label.size());
    type_width = std::max(type_width, t.type.size());
  }
  std::cout << fmt::format("{}: {}, {} topics\n", args.file, listing->kind, listing->topics.size());
  std::cout << fmt::format("  {:<{}}  {:<{}}  {:>9}  {:>8}  {:>8}  {}\n", "topic", label_width,
                           "type", type_width, "messages", "rate Hz", "span s", "gyrocal reads");
  for (const LogTopicInfo& t : listing->topics)
    std::cout << fmt::format("  {:<{}}  {:<{}}  {:>9}  {:>8}  {:>8.1f}  {}\n", t.label, label_width,
                             t.type, type_width, t.count,
                             t.rate_hz > 0 ? fmt::format("{:.1f}", t.rate_hz) : "-", t.duration_s,
                             joined(reads_of(t.content)));
  for (const std::string& note : listing->notes) std::cout << "note: " << note << "\n";
  return kExitOk;
}

int command_noise(const NoiseArgs& args) {
  if (args.list) return list_topics(args);
  auto map = parse_column_map(args.columns, args.separator);
  if (!map) return fail(map.error(), args.json);
  CsvReadOptions read;
  read.rate_hz = args.rate_hz;
  read.columns = *map;
  const NoiseSensor sensor = args.sensor == "accel" ? NoiseSensor::kAccel : NoiseSensor::kGyro;
  auto analysed =
      analyse_noise_file(args.file, read, args.taus, !args.no_terms, sensor, args.selection);
  if (!analysed) return fail(analysed.error(), args.json);
  const NoiseReport& report = *analysed;
  if (!args.kalibr.empty()) {
    // Kalibr wants both sensors: the other one's from the same record, where it has them.
    std::optional<NoiseReport> gyro, accel;
    (sensor == NoiseSensor::kGyro ? gyro : accel) = report;
    if (!gyro || (!accel && report.has_accel)) {
      const NoiseSensor other = gyro ? NoiseSensor::kAccel : NoiseSensor::kGyro;
      auto more = analyse_noise_file(args.file, read, args.taus, true, other, args.selection);
      if (!more) return fail(more.error(), args.json);
      (other == NoiseSensor::kGyro ? gyro : accel) = std::move(*more);
    }
    Status written =
        write_file_atomic(args.kalibr, kalibr_imu_yaml(*gyro, accel ? &*accel : nullptr));
    if (!written) return fail(written.error(), args.json);
  }
  if (!args.plot.empty()) {
    auto svg = gnuplot_svg(
        allan_script(args.file + ": overlapping Allan deviation, 68 % band, fitted terms",
                     report.axes, sensor == NoiseSensor::kAccel ? "g" : "°/s"));
    if (!svg) return fail(svg.error(), args.json);
    Status written =
        write_file_atomic(args.plot, "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n" + *svg);
    if (!written) return fail(written.error(), args.json);
  }
  if (args.json)
    std::cout << json_text(noise_to_json(report));
  else
    std::cout << noise_to_text(report);
  return kExitOk;
}

}  // namespace

void add_noise_command(CLI::App& app, int& exit_code) {
  auto noise = std::make_shared<NoiseArgs>();
  auto* cmd =
      app.add_subcommand("noise", "Allan deviation and noise terms of a rate log (the IMU still)");
  cmd->add_option("file", noise->file,
                  "CSV with gx,gy,gz (and t, unless --rate is given), a PX4 ULog, a ROS 1 bag, an "
                  "MCAP or a rosbag2 folder (docs/logs.md)")
      ->required();
  cmd->add_option(
      "--topic", noise->selection.topic,
      "a log's topic to read: sensor_combined, sensor_gyro:1, /imu/data_raw, ... (--list "
      "shows them)");
  cmd->add_flag("--list", noise->list, "list a log's topics (types, counts, rates) and exit");
  cmd->add_option("--rate", noise->rate_hz, "sample rate, Hz (default: from the t column)");
  cmd->add_option("--sensor", noise->sensor,
                  "whose columns: gyro (gx, gy, gz, deg/s) or accel (ax, ay, az, g)")
      ->check(CLI::IsMember({"gyro", "accel"}))
      ->capture_default_str();
  cmd->add_option("--columns", noise->columns,
                  "the log's own columns and units: t=timestamp:ns,gx=scaledGyroX:rad/s,... "
                  "(docs/csv.md)");
  cmd->add_option("--separator", noise->separator,
                  "what separates the columns: comma, semicolon, tab, space or pipe");
  cmd->add_option("--taus", noise->taus,
                  "octave, decade, all, or a list of taus in seconds: 0.1,1,10")
      ->capture_default_str();
  cmd->add_option("--from", noise->selection.from_s,
                  "analyse the record from this many seconds after its start");
  cmd->add_option("--to", noise->selection.to_s,
                  "analyse the record up to this many seconds after its start");
  cmd->add_flag("--allow-motion", noise->selection.allow_motion,
                "go on where the IMU moved in the record (refused by default), with a warning");
  cmd->add_flag("--json", noise->json, "print JSON (docs/noise.md)");
  auto* kalibr = cmd->add_option("--kalibr", noise->kalibr, "also write a Kalibr imu.yaml here");
  cmd->add_option("--plot", noise->plot, "also draw the Allan deviation into this SVG file");
  cmd->add_flag("--no-terms", noise->no_terms, "the Allan deviation alone: no noise terms fitted")
      ->excludes(kalibr);
  cmd->callback([noise, &exit_code] { exit_code = command_noise(*noise); });
}

}  // namespace gyrocal
