#!/usr/bin/python3
"""Times `gyrocal noise --no-terms` (CSV parsing included) against a plain numpy implementation of
the same overlapping Allan deviation (cumulative-sum form) on data already in memory, in one run,
and prints the ratio; then the whole `gyrocal noise`, whose noise-term fit and its errors numpy's
script has no counterpart for. Each figure is the fastest of three runs. Usage: bench/noise_vs_numpy.py [GYROCAL_BINARY] [SECONDS] [RATE_HZ]
(defaults: build/gyrocal, 3600 s, 1000 Hz: 10.8 M values)."""
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def octave_m(n):
    m, out = 1, []
    while m <= n // 2:
        out.append(m)
        m *= 2
    return out


def oadev_numpy(y, rate_hz, ms):
    """NIST SP 1065 eq. 14 on x = cumsum(y)/rate."""
    tau0 = 1.0 / rate_hz
    x = np.concatenate(([0.0], np.cumsum(y - y.mean()) * tau0))
    out = []
    for m in ms:
        d = x[2 * m:] - 2 * x[m:-m] + x[:-2 * m]
        out.append(np.sqrt(np.dot(d, d) / (2.0 * (m * tau0) ** 2 * d.size)))
    return np.array(out)


def timed_run(binary, args):
    """Wall seconds, peak memory (MB) and standard output of `BINARY ARGS`; exits on a failure."""
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as sink:
        child = subprocess.Popen([binary] + args, stdout=sink)
        # The child's own high-water mark (VmHWM starts afresh at exec), read until it exits.
        peak_kb = 0
        while child.poll() is None:
            try:
                with open(f"/proc/{child.pid}/status") as status:
                    for line in status:
                        if line.startswith("VmHWM:"):
                            peak_kb = max(peak_kb, int(line.split()[1]))
            except OSError:
                pass
            time.sleep(0.002)
        seconds = time.perf_counter() - start
        if child.returncode != 0:
            sys.exit(f"{' '.join([binary] + args)} failed with exit code {child.returncode}")
        sink.seek(0)
        return seconds, peak_kb / 1024.0, sink.read()


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else "build/gyrocal"
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 3600.0
    rate_hz = float(sys.argv[3]) if len(sys.argv) > 3 else 1000.0
    n = int(seconds * rate_hz)

    def record():
        rng = np.random.default_rng(1)
        return np.cumsum(rng.normal(0, 1e-4 / np.sqrt(rate_hz), (n, 3)), axis=0) + rng.normal(0, 0.1, (n, 3))

    ms = octave_m(n)

    def run_gyrocal(path, extra):
        """Wall seconds, peak memory (MB) and JSON output of `gyrocal noise PATH --json EXTRA`."""
        return timed_run(binary, ["noise", path, "--json"] + extra)

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "still.csv")
        y = record()
        np.savetxt(path, np.column_stack([np.arange(n) / rate_hz, y]), delimiter=",", header="t,gx,gy,gz",
                   comments="", fmt="%.6f")
        del y
        # The same work as numpy's: the Allan deviation alone. Then the whole analysis, with the
        # noise terms and their standard errors, which numpy's script does not do. Each the
        # fastest of three runs, the two tools' runs interleaved.
        curve, whole, numpy_times = [], [], []
        y = record()
        for _ in range(3):
            curve.append(run_gyrocal(path, ["--no-terms"]))
            whole.append(run_gyrocal(path, []))
            start = time.perf_counter()
            for axis in range(3):
                ours_numpy = oadev_numpy(y[:, axis], rate_hz, ms)
            numpy_times.append(time.perf_counter() - start)
        curve_s, curve_mb, out = min(curve)
        whole_s, whole_mb, _ = min(whole)
        numpy_s = min(numpy_times)

    import json
    theirs = np.array(json.loads(out)["axes"]["z"]["adev_dps"])
    agree = np.max(np.abs(theirs - ours_numpy) / ours_numpy)
    print(f"{n * 3 / 1e6:.1f} M values, octave taus ({len(ms)})")
    print(f"numpy overlapping ADEV, data in memory:            {numpy_s:.3f} s")
    print(f"gyrocal noise --no-terms, CSV parsing included:    {curve_s:.3f} s (peak memory {curve_mb:.0f} MB)")
    print(f"ratio numpy / gyrocal: {numpy_s / curve_s:.2f}  (results agree to {agree:.1e} relative)")
    print(f"gyrocal noise with the noise terms and their errors: {whole_s:.3f} s (peak memory {whole_mb:.0f} MB)")
    print(f"ratio numpy's ADEV alone / gyrocal's whole analysis: {numpy_s / whole_s:.2f}")


if __name__ == "__main__":
    main()
