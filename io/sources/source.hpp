// Sources turn the world into samples. Every kind (sim, replay, serial, hid) has this one small
// interface and is chosen by a spec string (source_spec.hpp).
#pragma once

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

// The few ways sources differ that the procedure must know of; one value, not a method each.
struct SourceTraits {
  // A live device (serial, hid): it streams whether or not a step is being captured, so a step
  // ends after the plan's duration rather than when the source says so (sim, replay); a read
  // can time out, and a capture that receives nothing for a while has stalled.
  bool live = false;
  // Every step's samples are already recorded (a replay): reading a step has no side effects
  // and can be repeated, so the procedure reads all the steps before it writes anything, and
  // bad input in any of them stops a run before it touches a session.
  bool recorded = false;
  // How long a live device may stay silent before the capture calls it stalled; 0 for the
  // default (StepCapture::stall_after_s). A logger that sends in bursts sets it (stall_s=).
  double stall_s = 0;
  // The source is one recording of the whole bench (a log): read outside any step, it
  // delivers all of it, from its first sample to its last; a step is the part of it the
  // step was found in.
  bool one_recording = false;
};

// What one read delivered: `samples` at the front of the buffer, and whether the step's data
// are complete (sim and replay end each step themselves; a live device never does, and a read
// that times out delivers 0 samples without ending anything).
struct ReadResult {
  size_t samples = 0;
  bool step_ended = false;
};

// A file that already holds the current step's samples in the session's raw format (a
// replay's input), as the source read it through: the session keeps the file itself (a hard
// link where it can) instead of writing the samples anew, and checks it is still what was read.
struct RecordedFile {
  std::string path;
  uint64_t bytes = 0;       // read from it
  uint64_t xxh3 = 0;        // the hash of those bytes (content_hash.hpp)
  int64_t modified_ns = 0;  // its modification time when the source opened it
};

class Source {
 public:
  virtual ~Source() = default;

  // The spec that reopens this source, canonical form (stored in the session).
  virtual std::string spec() const = 0;
  // Checks what can be checked cheaply before anything is captured or written (a replay: that
  // every step's file is there and its header names the columns needed).
  virtual Status preflight(const Plan& plan) = 0;
  // Prepares the capture of one step: a simulator places its virtual cube, a replay opens the
  // step's file, a device drops what it buffered before (the cube was still being placed).
  virtual Status begin_step(const Plan& plan, const Step& step) = 0;
  // Fills the front of `out`, waiting at most `timeout` for the first sample. A live device
  // can be read at any time, in a step or not; sim and replay only within a step.
  virtual Result<ReadResult> read(std::span<Sample> out, std::chrono::milliseconds timeout) = 0;
  // One recording of the whole bench (`record` without --step) holds what comes between two
  // steps as well: the platter stopped, the cube lifted off one placement and set on the next.
  // A source that knows what that looks like (sim) prepares it here, before `next`, and it is
  // then read as a step is; false: the source has nothing between its steps.
  virtual bool begin_handling(const Plan&, const Step& /*next*/) { return false; }
  // Releases the device (the destructor does too; a second close does nothing).
  virtual void close() {}

  // Valid after begin_step.
  virtual Channels channels() const = 0;
  virtual double nominal_rate_hz() const = 0;  // 0 when unknown
  virtual double full_scale_dps() const { return 2000; }
  // What kind of thing the source is, as the procedure needs to know (SourceTraits).
  virtual SourceTraits traits() const = 0;
  // Whether the samples' time stamps are on a clock every step of the bench shares, so that
  // the fit can tell how far apart in time the steps are: a simulator's are its bench time, a
  // recording's its file's own. A live device's steps are timed by the host's clock instead.
  virtual bool shared_clock() const { return false; }
  // The current step's RecordedFile, once its samples have all been read.
  virtual std::optional<RecordedFile> recorded_file() const { return std::nullopt; }
  // What the source noticed in the current step's data that the operator should know, once
  // the step is read (a replay: a last line cut short and left out).
  virtual std::vector<std::string> step_notes() const { return {}; }
  // What the source noticed as a whole, once preflight has run (a recording: the steps found
  // in it, what its reader noted).
  virtual std::vector<std::string> notes() const { return {}; }
  // The device's identity, which its calibration history is keyed by (docs/history.md): a HID
  // device's serial number ("hid:16c0:0486:SERIAL"), the USB serial number behind a serial port
  // ("usb:0403:6001:SERIAL"), the simulated unit ("sim", "sim:imu=mpu6050,seed=3"); empty
  // where the source cannot tell (a replay, a log: `--device NAME` names it).
  virtual std::string identity() const { return {}; }
};

// Moves to the front of `out` the samples a live source read ahead of the caller (its warm-up,
// lines beyond a full buffer), oldest first, and returns how many.
inline size_t hand_out_held(std::vector<Sample>& held, std::span<Sample> out) {
  const size_t n = std::min(out.size(), held.size());
  std::copy_n(held.begin(), n, out.begin());
  held.erase(held.begin(), held.begin() + static_cast<long>(n));
  return n;
}

// Hands out the next samples of a recording held in memory, from `cursor` up to `end`: the read
// of a source that read its file whole (a log). The step has ended when none are left.
inline ReadResult hand_out_recorded(const std::vector<Sample>& samples, size_t& cursor, size_t end,
                                    std::span<Sample> out) {
  end = std::min(end, samples.size());
  const size_t n = std::min(out.size(), end - std::min(cursor, end));
  std::copy_n(samples.begin() + static_cast<long>(cursor), n, out.begin());
  cursor += n;
  return ReadResult{.samples = n, .step_ended = n == 0};
}

struct SourceSpec;

// One kind of source: its spec prefix, how it is written, what it is, and how it opens. Every
// kind this build has is in one table (source_kinds), which also writes the usage that
// `--help` and the unknown-kind message show, the way libsigrok picks a driver by prefix.
struct SourceKind {
  const char* kind;   // the spec's prefix: "sim"
  const char* usage;  // "sim[,key=value...]"
  const char* about;  // one line for --help
  Result<std::unique_ptr<Source>> (*open)(const SourceSpec& spec);
};
const std::vector<SourceKind>& source_kinds();
// "sim[,key=value...] | replay:DIR": every kind's usage.
std::string source_usage();

// Opens a source from its spec ("sim,seed=3", "replay:DIR", ...) through the table; bad specs
// name the fix.
Result<std::unique_ptr<Source>> open_source(const std::string& spec);

}  // namespace gyrocal
