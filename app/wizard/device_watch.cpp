#include "app/wizard/device_watch.hpp"

namespace gyrocal {

Status DeviceWatch::poll(Procedure& procedure, size_t index) {
  if (lost_) return ok_status();
  if (!monitor_ || monitor_index_ != index) {
    monitor_.emplace(procedure.source(), procedure.plan(), procedure.plan().steps.at(index));
    monitor_index_ = index;
  }
  Status polled = monitor_->poll(std::chrono::milliseconds(0));
  if (!polled) {
    lose();
    return polled;
  }
  placement_ = monitor_->view();
  return ok_status();
}

void DeviceWatch::release() {
  monitor_.reset();
  placement_.reset();
}

void DeviceWatch::lose() {
  lost_ = true;
  release();
}

Status DeviceWatch::reconnect(Procedure& procedure) {
  if (!lost_) return ok_status();
  GYROCAL_TRY(procedure.reopen_source());
  lost_ = false;
  return ok_status();
}

}  // namespace gyrocal
