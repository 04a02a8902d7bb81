// Sample timing of a capture: count, duration, measured rate and missing samples.
//
// The time stamps are the logger's, so any sequence is accepted and none is trusted further
// than it shows itself:
// - Exact stamps (each sample its own t): the rate is (n − 1) / (t_last − t_first). An
//   interval longer than 1.5 nominal intervals counts round(dt / nominal) − 1 missing samples;
//   without a declared rate the median of the first kWarmUp positive intervals sets the
//   nominal one (they are then checked against it like every later interval).
// - Coarse stamps (a clock that ticks more slowly than the logger samples: 50 Hz stamped
//   every 0.1 s, five rows to a stamp): when at least a third of the first kWarmUp ticks carry
//   a repeated stamp, the stamps are read as the clock's resolution. The rate is then counted
//   between the first samples of the second and of the last tick (the first tick may be
//   partial), the duration is (n − 1) / rate, and a tick longer than 1.5 clock ticks counts the
//   samples its extra time should have held.
// - A stamp that goes backwards is counted (backwards()) and otherwise ignored; the caller
//   decides whether that is an error.
#pragma once

#include <array>
#include <cstdint>

namespace gyrocal {

class SampleTiming {
 public:
  static constexpr int kWarmUp = 15;  // positive intervals that set the nominal interval

  explicit SampleTiming(double nominal_rate_hz = 0);
  void add(double t_s) {
    // The common case inline (a long record's every sample): exact stamps past the warm-up,
    // the interval no gap.
    const double dt = t_s - t_last_;
    if (decided_ && !coarse_ && n_ > 0 && ticks_ >= 2 && dt > 0 && !(dt > 1.5 * nominal_dt_)) {
      last_tick_index_ = n_++;
      last_tick_t_ = t_last_ = t_s;
      return;
    }
    add_any(t_s);
  }

  // A record timed in parts at once: continued() is the timing of samples that come later in
  // the same record, judged against this one's nominal interval (its warm-up must be decided);
  // append() takes such a later part's samples after this one's, the interval across the cut
  // judged like every other. The whole is then what add() over every sample would have been.
  // Exact stamps only: append() returns false, and changes nothing, when either part is
  // coarse, this one's warm-up is not decided, or the later part starts at or before this one's
  // last stamp.
  SampleTiming continued() const;
  bool append(const SampleTiming& later);

  int64_t count() const { return n_; }
  int64_t gaps() const;
  double duration_s() const;
  double t_first_s() const { return t_first_; }
  double t_last_s() const { return t_last_; }  // the latest stamp that advanced
  double rate_hz() const;
  // Samples whose stamp equals the one before (0 for exact stamps), and samples stamped
  // earlier than the one before.
  int64_t repeated() const { return repeated_; }
  int64_t backwards() const { return backwards_; }
  // True when the stamps tick more coarsely than the samples (see above); the clock's tick,
  // the median positive interval, is then tick_s().
  bool coarse() const;
  double tick_s() const { return median_dt_; }

 private:
  void add_any(double t_s);
  // Sets the nominal interval (and coarse or exact) from the warm-up so far.
  void decide_nominal();
  void count_gap(double dt);
  double coarse_rate_hz() const;

  double declared_dt_ = 0;  // 1 / the declared rate, 0 when none
  int64_t n_ = 0;
  double t_first_ = 0, t_last_ = 0;
  int64_t repeated_ = 0, backwards_ = 0;
  // The warm-up: the first kWarmUp positive intervals and the repeats among them.
  std::array<double, kWarmUp> first_dts_{};
  int first_dt_count_ = 0;
  int64_t warm_up_repeats_ = 0;
  bool decided_ = false, coarse_ = false;
  double median_dt_ = 0;   // the warm-up's median positive interval
  double nominal_dt_ = 0;  // exact stamps: what an interval should be
  int64_t gaps_ = 0;       // exact stamps: counted as they come
  double lost_s_ = 0;      // coarse stamps: the time beyond one tick of every long tick
  // Coarse stamps: the index and stamp of the first sample of the second tick and of the
  // latest tick.
  int64_t second_tick_index_ = -1, last_tick_index_ = -1;
  double second_tick_t_ = 0, last_tick_t_ = 0;
  int ticks_ = 0;  // distinct stamps seen, up to 2
};

}  // namespace gyrocal
