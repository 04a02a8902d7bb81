#!/usr/bin/python3
"""Times `gyrocal noise --no-terms` on the same still record as gyrocal's CSV, as a ROS 2 MCAP (zstd
chunks, written by `gyrocal record`) and as a PX4 ULog (sensor_combined, written here by the ULog
specification), side by side in one run, against numpy's overlapping Allan deviation on the samples
already in memory. Each figure is the fastest of three runs, the formats' runs interleaved. It exits 1
when a binary log is read more slowly than the CSV. Usage: bench/logs_vs_csv.py [GYROCAL_BINARY]
[SECONDS] [RATE_HZ] (defaults: build/gyrocal, 3600 s, 1000 Hz)."""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from noise_vs_numpy import oadev_numpy, octave_m, timed_run  # noqa: E402


def write_ulog(path, t_s, gyro_rad, accel_mps2):
    """A ULog v1 with one topic, sensor_combined, one data message per sample."""
    header = b"ULog\x01\x12\x35" + bytes([1]) + np.uint64(0).tobytes()

    def message(kind, payload):
        return np.uint16(len(payload)).tobytes() + kind + payload

    flags = message(b"B", bytes(8) + bytes(8) + bytes(24))
    fmt = b"sensor_combined:uint64_t timestamp;float[3] gyro_rad;float[3] accelerometer_m_s2;"
    add = message(b"A", bytes([0]) + np.uint16(0).tobytes() + b"sensor_combined")
    record = np.dtype([("size", "<u2"), ("kind", "u1"), ("id", "<u2"), ("timestamp", "<u8"),
                       ("gyro", "<f4", 3), ("accel", "<f4", 3)])
    data = np.zeros(len(t_s), dtype=record)
    data["size"] = record.itemsize - 3
    data["kind"] = ord("D")
    data["timestamp"] = np.round(t_s * 1e6).astype(np.uint64)
    data["gyro"] = gyro_rad
    data["accel"] = accel_mps2
    with open(path, "wb") as out:
        out.write(header + flags + message(b"F", fmt) + add)
        out.write(data.tobytes())


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else "build/gyrocal"
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 3600.0
    rate_hz = float(sys.argv[3]) if len(sys.argv) > 3 else 1000.0
    n = int(seconds * rate_hz)
    rng = np.random.default_rng(1)
    # A still gyro: white noise and a slow walk, in °/s; gravity on the accelerometer. Rounded to
    # float32 first, as the ULog stores them, so that every format holds the same values.
    gyro_dps = (np.cumsum(rng.normal(0, 1e-4 / np.sqrt(rate_hz), (n, 3)), axis=0) +
                rng.normal(0, 0.1, (n, 3)))
    gyro_rad = (gyro_dps * np.pi / 180).astype(np.float32)
    gyro_dps = gyro_rad.astype(np.float64) * 180 / np.pi
    accel = np.tile(np.array([0, 0, 9.80665], dtype=np.float32), (n, 1))
    t_s = np.arange(n) / rate_hz
    with tempfile.TemporaryDirectory() as tmp:
        csv_dir = os.path.join(tmp, "replay")
        os.mkdir(csv_dir)
        csv = os.path.join(csv_dir, "still.csv")
        np.savetxt(csv, np.column_stack([t_s, gyro_dps, accel / 9.80665]), delimiter=",",
                   header="t,gx,gy,gz,ax,ay,az", comments="", fmt="%.9f")
        plan = os.path.join(tmp, "plan.toml")
        with open(plan, "w") as p:
            p.write(subprocess.run([binary, "plan", "show"], capture_output=True, text=True,
                                   check=True).stdout.replace('id = "x-z-0"', 'id = "still"'))
        mcap = os.path.join(tmp, "still.mcap")
        subprocess.run([binary, "record", "--source", "replay:" + csv_dir, "--plan", plan,
                        "--step", "still", "-o", mcap], check=True, stderr=subprocess.DEVNULL)
        ulog = os.path.join(tmp, "still.ulg")
        write_ulog(ulog, t_s, gyro_rad, accel)
        sizes = {name: os.path.getsize(path) / 1e6 for name, path in
                 (("CSV", csv), ("MCAP", mcap), ("ULog", ulog))}
        times = {"CSV": [], "MCAP": [], "ULog": []}
        numpy_times = []
        for _ in range(3):
            for name, path in (("CSV", csv), ("MCAP", mcap), ("ULog", ulog)):
                times[name].append(timed_run(binary, ["noise", path, "--no-terms", "--json"]))
            start = time.perf_counter()
            for axis in range(3):
                ours_numpy = oadev_numpy(gyro_dps[:, axis], rate_hz, octave_m(n))
            numpy_times.append(time.perf_counter() - start)
    numpy_s = min(numpy_times)
    print(f"{n / 1e6:.1f} M samples ({seconds:.0f} s at {rate_hz:.0f} Hz), gyrocal noise --no-terms, "
          "reading included; the fastest of three runs")
    print(f"numpy overlapping ADEV, data in memory:  {numpy_s:.3f} s")
    best = {}
    for name in ("CSV", "MCAP", "ULog"):
        s, mb, out = min(times[name])
        best[name] = s
        theirs = np.array(json.loads(out)["axes"]["z"]["adev_dps"])
        agree = np.max(np.abs(theirs - ours_numpy) / ours_numpy)
        print(f"{name:5} {sizes[name]:8.0f} MB  {s:7.3f} s  {n / s / 1e6:5.1f} M samples/s  "
              f"peak memory {mb:6.0f} MB  agrees with numpy to {agree:.1e}")
    slower = [name for name in ("MCAP", "ULog") if best[name] > best["CSV"]]
    if slower:
        print("target missed: " + ", ".join(slower) + " read more slowly than the CSV")
        sys.exit(1)
    print("target met: each binary log is read at least as fast as the CSV")


if __name__ == "__main__":
    main()
