// A serial device for the tests: the master side of a real pseudo-terminal, written by a thread
// that plays a firmware, while the code under test opens the slave by its name. One firmware
// prints given lines; another prints the simulator's samples of every step of a plan as csv
// lines (t,gx,gy,gz,ax,ay,az,mx,my,mz,temp), faster than real time.
#pragma once

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <fmt/format.h>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include "io/formats/plan_file.hpp"
#include "io/sources/sim_source.hpp"

namespace gyrocal::testing {

class PtyDevice {
 public:
  PtyDevice() {
    char name[256];
    int slave = -1;
    if (openpty(&master_, &slave, name, nullptr, nullptr) != 0) return;
    termios raw{};
    tcgetattr(slave, &raw);
    cfmakeraw(&raw);
    tcsetattr(slave, TCSANOW, &raw);
    slave_ = slave;  // kept open so that the pty lives between the source's opens
    path_ = name;
    // Non-blocking: once nothing reads the slave its buffer fills, and a blocked write would
    // keep stop() from joining the firmware's thread.
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  ~PtyDevice() {
    stop();
    if (master_ >= 0) ::close(master_);
    if (slave_ >= 0) ::close(slave_);
  }
  const std::string& path() const { return path_; }

  // Writes all of `text` unless stopped first; false when the pty is gone.
  bool write_all(const std::string& text) {
    size_t done = 0;
    while (done < text.size() && !stop_) {
      const ssize_t n = ::write(master_, text.data() + done, text.size() - done);
      if (n > 0) {
        done += static_cast<size_t>(n);
      } else if (n < 0 && errno == EAGAIN) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the reader is behind
      } else {
        return false;
      }
    }
    return true;
  }

  // Prints line(i) every `period`, `count` lines.
  void play(std::function<std::string(int)> line, std::chrono::milliseconds period, int count) {
    thread_ = std::thread([this, line, period, count] {
      for (int i = 0; i < count && !stop_; ++i) {
        if (!write_all(line(i))) return;
        std::this_thread::sleep_for(period);
      }
    });
  }
  // The simulated bench's samples for each step of `plan` in turn, `speed` times faster than
  // real time, with a gap of device time between steps (the cube being moved).
  void play_steps(Plan plan, double speed) {
    thread_ = std::thread([this, plan, speed] {
      SimSource sim(SimConfig{}, "sim");
      std::vector<Sample> buffer(50);
      double offset = 0;
      for (const Step& step : plan.steps) {
        if (!sim.begin_step(plan, step).ok()) return;
        for (;;) {
          auto r = sim.read(buffer, std::chrono::milliseconds(100));
          if (!r.ok() || r->step_ended || stop_) break;
          std::string text;
          for (size_t i = 0; i < r->samples; ++i) {
            const Sample& s = buffer[i];
            text += fmt::format(
                "{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.3f},{:.3f},{:.3f},{:.3f}\n",
                offset + s.t_s, s.gyro_dps.x(), s.gyro_dps.y(), s.gyro_dps.z(), s.accel_g.x(),
                s.accel_g.y(), s.accel_g.z(), s.mag.x(), s.mag.y(), s.mag.z(), s.temp_c);
          }
          if (!write_all(text)) return;
          const double seconds = static_cast<double>(r->samples) / SimConfig{}.rate_hz / speed;
          std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
        }
        offset += step.duration_s + 5;
        if (stop_) return;
      }
    });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // The cable pulled out: the slave's reads fail from now on.
  void unplug() {
    stop();
    ::close(master_);
    master_ = -1;
    ::close(slave_);
    slave_ = -1;
  }

 private:
  int master_ = -1, slave_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

// The live bench of the run and wizard tests: `device` plays the simulator's default plan with
// 30 s of device time per placement at 15× real time, and the plan written to `plan_path`
// captures 10 s of each: the margin lets a step start late and still see one placement. The
// firmware is a thread of the test, so a loaded machine can pause it for longer than a real
// device's silence: the tests give the source stall_s=20.
inline void play_live_bench(PtyDevice& device, const std::string& plan_path) {
  Plan device_plan = default_plan();
  for (Step& s : device_plan.steps) s.duration_s = 30;
  device.play_steps(device_plan, 15);
  Plan plan = default_plan();
  for (Step& s : plan.steps) s.duration_s = 10;
  std::ofstream(plan_path) << plan_to_toml(plan);
}

}  // namespace gyrocal::testing
