#include "core/checks/static_window.hpp"

namespace gyrocal {

void StaticWindowCollector::use(const Sample& s) {
  if (used_++ == 0) first_used_t_s_ = s.t_s;
  last_used_t_s_ = s.t_s;
  for (int a = 0; a < 3; ++a) accel_[static_cast<size_t>(a)].add(s.accel_g[a]);
  gyro_sum_ += s.gyro_dps;
  temp_sum_c_ += s.temp_c;
  const Eigen::Vector3d before = s.mag - mag_mean_;
  mag_mean_ += before / static_cast<double>(used_);
  mag_m2_ += before.cwiseProduct(s.mag - mag_mean_);
}

bool StaticWindowCollector::turns(const Sample& s) {
  if (!(s.gyro_dps.norm() < stopped_dps_)) return true;
  if (baseline_n_ < kMinSamples) {
    baseline_sum_dps_ += s.gyro_dps;
    ++baseline_n_;
    return false;
  }
  const Eigen::Vector3d baseline = baseline_sum_dps_ / static_cast<double>(baseline_n_);
  return !((s.gyro_dps - baseline).norm() < turning_dps_);
}

void StaticWindowCollector::add(const Sample& s) {
  if (!open_) return;
  if (rotating_ && turns(s)) {
    open_ = false;  // the platter turns: what the margin holds goes with it
    margin_.clear();
    return;
  }
  if (!started_) first_t_s_ = s.t_s;
  started_ = true;
  last_t_s_ = s.t_s;
  margin_.push_back(s);
  while (!margin_.empty() && s.t_s - margin_.front().t_s > kSpinUpMarginS) {
    use(margin_.front());
    margin_.pop_front();
  }
}

std::optional<StaticWindow> StaticWindowCollector::window() const {
  StaticWindowCollector all = *this;
  if (all.open_)  // nothing turned: a still record throughout, its last samples included
    for (const Sample& s : margin_) all.use(s);
  if (all.used_ < kMinSamples) return std::nullopt;
  StaticWindow w;
  w.n = all.used_;
  w.duration_s = all.last_used_t_s_ - all.first_used_t_s_;
  w.t_s = (all.last_used_t_s_ + all.first_used_t_s_) / 2;
  for (int a = 0; a < 3; ++a) {
    const BlockingSem& c = all.accel_[static_cast<size_t>(a)];
    w.accel_mean_g[a] = c.mean();
    w.accel_sem_g[a] = c.sem();
  }
  w.gyro_mean_dps = all.gyro_sum_ / static_cast<double>(all.used_);
  w.temp_c = all.temp_sum_c_ / static_cast<double>(all.used_);
  w.mag_std = (all.mag_m2_ / static_cast<double>(all.used_ - 1)).cwiseSqrt();
  return w;
}

}  // namespace gyrocal
