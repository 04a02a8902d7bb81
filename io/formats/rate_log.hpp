// A whole rate log, for the noise analysis, kept as what the Allan deviation needs: per axis
// the running sums S_k = Σ_{i<k} (y_i − y_0) (°/s · samples, or g · samples for the
// accelerometer's columns; k = 0..n; see core/noise/allan.hpp),
// its sample rate (given, or measured from t) and its missing samples. One array per axis, filled
// as the CSV (docs/csv.md) is read: a long file in parts at once, one per core
// (io/formats/csv_parts.hpp), with the very sums, notes and errors of the reader alone.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/base/result.hpp"
#include "io/formats/csv_reader.hpp"

namespace gyrocal {

// Whose columns a noise analysis reads: the gyro's (gx, gy, gz, °/s) or the accelerometer's
// (ax, ay, az, g).
enum class NoiseSensor { kGyro, kAccel };
const char* to_string(NoiseSensor sensor);

// Leaves a vector's new elements uninitialised: the parts write every one of them, and a
// zeroing pass over hundreds of megabytes would cost as much as their parse.
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using SumArray = std::vector<double, UninitialisedAllocator<double>>;

struct RateLog {
  std::array<SumArray, 3> sums;
  int64_t n = 0;  // rate samples
  double rate_hz = 0;
  double duration_s = 0;
  int64_t gaps = 0;
  std::vector<std::string> notes;  // what the reader let pass (CsvSampleReader::notes)
  uint64_t xxh3 = 0;       // the file's content hash (content_hash.hpp), where asked for, else 0
  bool has_accel = false;  // the file has the accelerometer's columns too
  size_t parts = 0;        // the parts it was read in at once; 0: by the reader alone
};

inline constexpr uint64_t kPartsFromBytes = uint64_t{1} << 20;
struct RateLogReading {
  NoiseSensor sensor = NoiseSensor::kGyro;
  // The content hash costs a pass of its own when the file is read in parts: a session's check
  // that a step's raw file still holds its samples asks for it, `noise` on a log does not.
  bool hash = false;
  // How many parts to read at once: by default one per core from kPartsFromBytes on, 0 the
  // reader alone (tests and the fuzzer compare the two).
  std::optional<size_t> parts;
};
Result<RateLog> load_rate_log(const std::string& path, const CsvReadOptions& options,
                              const RateLogReading& reading = {});

// The same of samples as they come (a log's topic, io/logs/, read message by message): the
// sensor's readings summed, a sample without one passed over; the rate given, or from their
// times.
class RateLogBuilder {
 public:
  RateLogBuilder(NoiseSensor sensor, std::optional<double> rate_hz);
  ~RateLogBuilder();
  RateLogBuilder(RateLogBuilder&&) noexcept;
  // Room for the samples to come (a log's count of messages): the sums then never regrow.
  void reserve(size_t samples);
  void add(const Sample& sample);
  // `what` names the samples in errors.
  Result<RateLog> finish(bool has_accel, const std::string& what) &&;

 private:
  struct Sums;
  std::unique_ptr<Sums> sums_;
  Eigen::Vector3d Sample::*column_;
  std::optional<double> rate_hz_;
};

}  // namespace gyrocal
