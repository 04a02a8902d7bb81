// Source `replay:DIR`: recorded captures, one file per step named for it: <step-id>.csv
// (csv_reader.hpp), or a log of the step, <step-id>.ulg, .bag, .mcap, .db3 or a rosbag2 folder
// <step-id>/ (io/logs/log_recording.hpp, its topics chosen by the spec's topic=, accel_topic=
// and mag_topic=). A session's own steps/ folder is such a directory, so any session can be
// replayed.
#pragma once

#include <optional>

#include "io/formats/csv_reader.hpp"
#include "io/logs/log_recording.hpp"
#include "io/sources/source.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

class ReplaySource final : public Source {
 public:
  static Result<std::unique_ptr<Source>> open(const SourceSpec& spec);
  // How a session's kept step files are read again (the report, the noise of a still step):
  // with the replay's rate, column map and separator when the session was made from one
  // (`source_spec`), gyrocal's own CSV otherwise.
  static CsvReadOptions read_options_for(const std::string& source_spec);

  std::string spec() const override { return spec_; }
  Status preflight(const Plan& plan) override;
  Status begin_step(const Plan& plan, const Step& step) override;
  Result<ReadResult> read(std::span<Sample> out, std::chrono::milliseconds timeout) override;
  Channels channels() const override {
    return log_ ? log_->channels : reader_ ? reader_->channels() : Channels{};
  }
  double nominal_rate_hz() const override { return rate_hz_; }
  bool shared_clock() const override { return true; }
  double full_scale_dps() const override { return full_scale_dps_; }
  SourceTraits traits() const override { return {.recorded = true}; }
  std::optional<RecordedFile> recorded_file() const override;
  std::vector<std::string> step_notes() const override {
    return log_ ? log_->notes : reader_ ? reader_->notes() : std::vector<std::string>{};
  }

 private:
  // The step's file: its CSV, else its log; the CSV's name when there is neither.
  std::string step_path(const Step& step) const;
  CsvReadOptions read_options() const;

  std::string spec_, dir_;
  double rate_hz_ = 0, full_scale_dps_ = 2000;
  ColumnMap columns_;  // a log's own names, units and separator
  std::optional<CsvSampleReader> reader_;
  LogTopics topics_;                 // a step's log: which topics
  std::optional<LogRecording> log_;  // the step's log, read whole
  size_t log_cursor_ = 0;
  bool read_through_ = false;  // the step's file read to its end
};

}  // namespace gyrocal
