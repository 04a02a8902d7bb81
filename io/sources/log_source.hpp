// Source `log:FILE[,topic=T][,accel_topic=T][,mag_topic=T|none][,segments=FILE]`: one
// recording of the whole bench, a PX4 ULog, a ROS 1 bag, an MCAP or a rosbag2 folder
// (io/logs/log_recording.hpp), its steps found in it by core/segment/step_finder.hpp or set
// by hand in a segments file (io/formats/segments_file.hpp). Each step is then read as a
// replay's is, through the same step capture and checks as a live one. A recording that does
// not match the plan is refused before anything is captured, with what was found.
#pragma once

#include <optional>
#include <vector>

#include "io/logs/log_recording.hpp"
#include "io/sources/source.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

class LogSource final : public Source {
 public:
  static Result<std::unique_ptr<Source>> open(const SourceSpec& spec);

  std::string spec() const override { return spec_; }
  Status preflight(const Plan& plan) override;
  Status begin_step(const Plan& plan, const Step& step) override;
  Result<ReadResult> read(std::span<Sample> out, std::chrono::milliseconds timeout) override;
  Channels channels() const override { return recording_ ? recording_->channels : Channels{}; }
  double nominal_rate_hz() const override { return rate_hz_; }
  double full_scale_dps() const override { return full_scale_dps_; }
  SourceTraits traits() const override { return {.recorded = true, .one_recording = true}; }
  bool shared_clock() const override { return true; }
  std::vector<std::string> step_notes() const override;
  std::vector<std::string> notes() const override { return notes_; }

 private:
  struct Range {
    size_t first = 0, end = 0;
    std::string found;  // where, for the step's notes
  };
  Status load();
  Status find_steps(const Plan& plan);

  std::string spec_, path_, segments_path_;
  LogTopics topics_;
  double full_scale_dps_ = 2000, rate_hz_ = 0;
  std::optional<LogRecording> recording_;
  std::string plan_key_;                      // the plan the ranges were found for
  std::vector<std::optional<Range>> ranges_;  // by the plan's step
  std::vector<std::string> notes_;
  size_t cursor_ = 0, end_ = 0;
  std::optional<size_t> step_;  // the step being read; none: the whole recording
  bool whole_read_ = false;
};

}  // namespace gyrocal
