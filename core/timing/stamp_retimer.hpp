// Time stamps from a clock coarser than the sampling: a logger at 50 Hz whose clock ticks every
// 0.1 s writes five rows with one t. The stamps are then the clock's resolution, not the
// samples' times, and the live checks (settling windows, whole periods of a line, the
// magnetometer's phase) would see a staircase. StampRetimer gives each sample a time on the
// straight line t = a + b·(i + ½) fitted by least squares to the ticks' first rows (row i,
// stamp T) over the kWindow ticks around it (kLookahead ahead; only those on its side of a
// gap, an interval between ticks over 1.5 times their median): for floor-stamped ticks the
// first row's true time lies in [T, T + 1/rate), so the line's error shrinks with the ticks it
// spans, far below a sample period. A tick where the line leaves [T, next T) (a gap, a rate
// change) has its rows spaced evenly from T, at the line's interval where the tick has room
// for it, else up to the next tick. Exact stamps, and every sample
// before the first repeated stamp, pass unchanged. Memory: the rows of kLookahead ticks.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "core/base/sample.hpp"

namespace gyrocal {

class StampRetimer {
 public:
  static constexpr int kLookahead = 32, kWindow = 64;

  // The next sample, its t as the logger stamped it (never decreasing); the samples whose
  // time is settled are appended to `out`, in order.
  void add(const Sample& s, std::vector<Sample>& out);
  // The record has ended: the samples still held, appended to `out`.
  void finish(std::vector<Sample>& out);

  // Samples whose stamp repeats the one before, and how many are held now.
  int64_t repeated() const { return repeated_; }
  size_t held() const { return held_.size(); }
  // The clock's mean tick and rows per tick, from the second tick to the last (the first may
  // be partial); nullopt before three ticks.
  std::optional<double> tick_s() const;
  std::optional<double> rows_per_tick() const;

 private:
  struct TickStart {
    int64_t row;  // the tick's first row, counted from the record's first
    double t_s;   // its stamp
  };
  // t = origin.t_s + a + b·(row − origin.row + ½): the line through the ticks around one.
  struct Line {
    TickStart origin{};
    double a = 0, b = 0;
  };
  Line line_around(size_t tick) const;
  // Releases the oldest held tick, `next` the start of the one after it (none at the end).
  void release_tick(const std::optional<TickStart>& next, std::vector<Sample>& out);

  int64_t rows_ = 0, repeated_ = 0;
  bool coarse_ = false;  // a repeated stamp has been seen: from then on, ticks are held
  std::deque<Sample> held_;
  // The starts of the released ticks kept for the fit (at most kWindow − kLookahead) and of
  // the held ones, oldest first; `released_ticks_` of them are released.
  std::deque<TickStart> starts_;
  size_t released_ticks_ = 0;
  int64_t ticks_ = 0;  // every tick start seen
  TickStart second_{}, last_{};
};

}  // namespace gyrocal
