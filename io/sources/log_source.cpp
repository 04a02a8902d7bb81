#include "io/sources/log_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "core/base/text.hpp"
#include "core/segment/step_finder.hpp"
#include "io/formats/plan_file.hpp"
#include "io/formats/segments_file.hpp"
#include "io/logs/log_file.hpp"

namespace gyrocal {

Result<std::unique_ptr<Source>> LogSource::open(const SourceSpec& spec) {
  if (spec.address.empty())
    return bad_input("source 'log' needs a file: log:FILE (a ULog, a ROS bag, an MCAP)");
  if (!std::filesystem::exists(spec.address))
    return bad_input("source '" + spec.to_string() + "': " + spec.address + ": no such file");
  if (!is_log_file(spec.address))
    return bad_input("source '" + spec.to_string() + "': " + spec.address +
                     " is not a log this gyrocal reads (a PX4 ULog, a ROS 1 or ROS 2 bag: "
                     "docs/logs.md); a CSV per step is replay:DIR");
  auto source = std::unique_ptr<LogSource>(new LogSource());
  source->spec_ = spec.to_string();
  source->path_ = spec.address;
  for (const auto& [key, value] : spec.options) {
    if (key == "topic") {
      source->topics_.gyro = value;
    } else if (key == "accel_topic") {
      source->topics_.accel = value;
    } else if (key == "mag_topic") {
      source->topics_.mag = value;
    } else if (key == "temp_topic") {
      source->topics_.temp = value;
    } else if (key == "segments") {
      source->segments_path_ = value;
    } else if (key == "full_scale_dps") {
      auto x = spec_number(spec, key, value);
      if (!x) return x.error();
      if (!(*x > 0))
        return bad_input("source '" + spec.to_string() + "': full_scale_dps must be positive");
      source->full_scale_dps_ = *x;
    } else {
      return bad_input("source '" + spec.to_string() + "': unknown log option '" + key +
                       "' (known: topic, accel_topic, mag_topic, temp_topic, segments, "
                       "full_scale_dps)");
    }
  }
  // Read now: a damaged log is an error before anything else, and the channels are known.
  GYROCAL_TRY(source->load());
  return std::unique_ptr<Source>(std::move(source));
}

Status LogSource::load() {
  if (recording_) return ok_status();
  auto read = read_log_recording(path_, topics_, "log:" + path_ + ",");
  if (!read) return read.error();
  recording_ = std::move(*read);
  const auto& s = recording_->samples;
  const double span = s.back().t_s - s.front().t_s;
  rate_hz_ = span > 0 ? static_cast<double>(s.size() - 1) / span : 0;
  for (const std::string& note : recording_->notes) notes_.push_back(path_ + ": " + note);
  return ok_status();
}

namespace {
std::string found_text(const FoundStep& f) {
  std::string parts = fmt::format("still {:.1f} s", f.still_s);
  if (f.turning_s > 0) parts += fmt::format(", turning {:.1f} s", f.turning_s);
  return fmt::format("the recording's {:.1f}–{:.1f} s ({}{})", f.start_s, f.end_s, parts,
                     f.pose.empty() ? "" : "; " + f.pose);
}
}  // namespace

// Where each step is: from the segments file, or found in the recording.
Status LogSource::find_steps(const Plan& plan) {
  const std::string key = plan_to_toml(plan);
  if (!ranges_.empty() && key == plan_key_) return ok_status();
  GYROCAL_TRY(load());
  const std::vector<Sample>& samples = recording_->samples;
  const double t_zero = samples.front().t_s;
  std::vector<std::optional<Range>> ranges(plan.steps.size());
  if (!segments_path_.empty()) {
    auto file = read_segments_file(segments_path_);
    if (!file) return file.error();
    auto segments = segments_for_plan(*file, plan, segments_path_);
    if (!segments) return segments.error();
    const double length_s = samples.back().t_s - t_zero;
    for (size_t i = 0; i < segments->size(); ++i) {
      const Segment& seg = (*segments)[i];
      if (seg.start_s > length_s)
        return bad_input(
            fmt::format("{}: step {} starts at {:g} s, after the recording ends "
                        "({:.1f} s from its first sample)",
                        segments_path_, seg.step, seg.start_s, length_s));
      Range r;
      auto at = [&](double t) {
        return static_cast<size_t>(
            std::lower_bound(samples.begin(), samples.end(), t_zero + t,
                             [](const Sample& s, double v) { return s.t_s < v; }) -
            samples.begin());
      };
      r.first = at(seg.start_s);
      r.end = std::min(samples.size(), at(seg.end_s));
      if (r.end < r.first + 2)
        return bad_input(fmt::format("{}: step {} at {:g}–{:g} s holds fewer than two samples",
                                     segments_path_, seg.step, seg.start_s, seg.end_s));
      r.found = fmt::format("the recording's {:g}–{:g} s, as {} sets it", seg.start_s, seg.end_s,
                            segments_path_);
      ranges[i] = r;
    }
  } else {
    const StepFinding found = find_plan_steps(samples, plan, recording_->channels);
    const std::string table =
        fmt::format("{:>8} {:>8}  {:<8} {:>7}  {:<34} {}\n", "start_s", "end_s", "motion", "rate",
                    "pose (as measured)", "taken as") +
        joined(found.table, "\n");
    if (!found.matches()) {
      // The steps matched, as a segments file to start from.
      std::string segments = "step,start_s,end_s";
      for (size_t i = 0; i < plan.steps.size(); ++i)
        if (const auto& f = found.steps[i])
          segments += fmt::format("\n{},{:.1f},{:.1f}", plan.steps[i].id, f->start_s, f->end_s);
      return bad_input(fmt::format(
          "{}: the recording does not match plan '{}':\n  - {}\nWhat was found in it (seconds "
          "from its first sample):\n{}\nRecord the steps again, or set them by hand with "
          "--segments FILE (docs/logs.md); the steps matched, as such a file:\n{}",
          path_, plan.name, joined(found.problems, "\n  - "), table, segments));
    }
    for (size_t i = 0; i < plan.steps.size(); ++i) {
      const FoundStep& f = *found.steps[i];
      ranges[i] = Range{f.first, f.end, found_text(f)};
    }
    notes_.push_back(fmt::format("{}: the plan's {} steps found in the recording:\n{}", path_,
                                 plan.steps.size(), table));
  }
  ranges_ = std::move(ranges);
  plan_key_ = key;
  return ok_status();
}

Status LogSource::preflight(const Plan& plan) {
  return find_steps(plan);
}

Status LogSource::begin_step(const Plan& plan, const Step& step) {
  GYROCAL_TRY(find_steps(plan));
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    if (plan.steps[i].id != step.id) continue;
    const Range& r = ranges_.at(i).value();
    step_ = i;
    cursor_ = r.first;
    end_ = r.end;
    return ok_status();
  }
  return bad_input("no step '" + step.id + "' in the plan");
}

Result<ReadResult> LogSource::read(std::span<Sample> out, std::chrono::milliseconds) {
  // Outside a step: the whole recording (read when the source opened), once.
  if (!step_ && !whole_read_) {
    whole_read_ = true;
    cursor_ = 0;
    end_ = recording_->samples.size();
  }
  return hand_out_recorded(recording_->samples, cursor_, end_, out);
}

std::vector<std::string> LogSource::step_notes() const {
  if (!step_ || !ranges_.at(*step_)) return {};
  return {"from " + ranges_.at(*step_)->found};
}

}  // namespace gyrocal
