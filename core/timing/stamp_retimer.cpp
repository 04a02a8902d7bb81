#include "core/timing/stamp_retimer.hpp"

#include <algorithm>
#include <cmath>

namespace gyrocal {

namespace {
// Rows held beyond which a tick is released with fewer ticks ahead of it (a slow clock over a
// fast logger: a 1 s tick at 32 kHz).
constexpr size_t kMaxHeldRows = size_t{1} << 16;
}  // namespace

void StampRetimer::add(const Sample& s, std::vector<Sample>& out) {
  if (rows_ == 0 || s.t_s != starts_.back().t_s) {
    const TickStart start{rows_, s.t_s};
    if (!coarse_ && !starts_.empty()) release_tick(start, out);
    starts_.push_back(start);
    if (++ticks_ == 2) second_ = start;
    last_ = start;
  } else {
    ++repeated_;
    coarse_ = true;
  }
  held_.push_back(s);
  ++rows_;
  for (;;) {
    const size_t pending = starts_.size() - released_ticks_;
    if (pending > kLookahead + 1 || (pending > 1 && held_.size() > kMaxHeldRows))
      release_tick(starts_[released_ticks_ + 1], out);
    else
      break;
  }
}

void StampRetimer::finish(std::vector<Sample>& out) {
  while (released_ticks_ < starts_.size()) {
    std::optional<TickStart> next;
    if (released_ticks_ + 1 < starts_.size()) next = starts_[released_ticks_ + 1];
    release_tick(next, out);
  }
}

void StampRetimer::release_tick(const std::optional<TickStart>& next, std::vector<Sample>& out) {
  const size_t c = released_ticks_;
  const TickStart tick = starts_[c];
  const int64_t k = (next ? next->row : rows_) - tick.row;
  if (coarse_) {
    const Line line = line_around(c);
    auto on_line = [&](int64_t j) {
      return line.origin.t_s + line.a +
             line.b * (static_cast<double>(tick.row + j - line.origin.row) + 0.5);
    };
    const bool fits = line.b > 0 && on_line(0) >= tick.t_s && (!next || on_line(k - 1) < next->t_s);
    // Off the line: evenly from the stamp, at the line's interval where the tick has room (the
    // tick before a gap), else up to the next tick.
    double step_s = std::max(line.b, 0.0);
    if (next)
      step_s =
          std::min(step_s > 0 ? step_s : HUGE_VAL, (next->t_s - tick.t_s) / static_cast<double>(k));
    for (int64_t j = 0; j < k; ++j)
      held_[static_cast<size_t>(j)].t_s =
          fits ? on_line(j) : tick.t_s + static_cast<double>(j) * step_s;
  }
  for (int64_t j = 0; j < k; ++j) {
    out.push_back(held_.front());
    held_.pop_front();
  }
  ++released_ticks_;
  while (released_ticks_ > static_cast<size_t>(kWindow - kLookahead)) {
    starts_.pop_front();
    --released_ticks_;
  }
}

StampRetimer::Line StampRetimer::line_around(size_t c) const {
  // The ticks on the same side of any gap as tick c: a gap is an interval between two tick
  // starts over 1.5 times the window's median interval.
  std::vector<double> intervals;
  for (size_t i = 1; i < starts_.size(); ++i)
    intervals.push_back(starts_[i].t_s - starts_[i - 1].t_s);
  size_t lo = c, hi = c;
  if (!intervals.empty()) {
    std::vector<double> sorted = intervals;
    const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
    std::nth_element(sorted.begin(), middle, sorted.end());
    const double gap_s = 1.5 * *middle;
    while (lo > 0 && intervals[lo - 1] <= gap_s) --lo;
    while (hi + 1 < starts_.size() && intervals[hi] <= gap_s) ++hi;
  }
  // Least squares of the stamps on the rows (the record's first tick may be partial: left
  // out), centred on the oldest for accuracy.
  Line line{.origin = starts_[lo]};
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = lo; i <= hi; ++i) {
    const TickStart& p = starts_[i];
    if (p.row == 0) continue;
    const double x = static_cast<double>(p.row - line.origin.row), y = p.t_s - line.origin.t_s;
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  if (n < 2) return line;
  const double var = sxx - sx * sx / n;
  line.b = var > 0 ? (sxy - sx * sy / n) / var : 0;
  line.a = (sy - line.b * sx) / n;
  return line;
}

std::optional<double> StampRetimer::tick_s() const {
  if (ticks_ < 3) return std::nullopt;
  return (last_.t_s - second_.t_s) / static_cast<double>(ticks_ - 2);
}

std::optional<double> StampRetimer::rows_per_tick() const {
  if (ticks_ < 3) return std::nullopt;
  return static_cast<double>(last_.row - second_.row) / static_cast<double>(ticks_ - 2);
}

}  // namespace gyrocal
