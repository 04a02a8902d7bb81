#!/usr/bin/python3
"""Times `gyrocal run --source replay:DIR` (the whole process: every step read through the live
checks, the session written and fsynced, the fit) against bench/pandas_fit.py (pandas reads the
same CSV files, numpy averages them and solves the linear fit: no checks, no session) on the
same files, side by side in one run, and prints the ratio, the samples per second and the peak
memory of each. The data: nine gyro-only steps of the seed's plan simulated by gyrocal, 3.6 M
samples at each sample rate, and at 1 kHz a quarter as long again, to show that memory does
not grow with the capture's length.
Usage: bench/run_vs_pandas.py [GYROCAL_BINARY] [REPEATS] (defaults: build/gyrocal, 3)
Targets (docs/benchmarks.md): gyrocal at least 3x faster at 1 kHz and at 20 kHz, at least
5 M samples/s of wall time; exits 1 when one is missed."""
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PYTHON = "/usr/bin/python3"  # Debian's, where python3-pandas is installed
STEPS = 9


def run_measured(command):
    """Wall and CPU seconds and peak memory (MB) of one run of `command`, and its output: the
    kernel's accounting of that child alone (wait4), not of every child of this script."""
    start = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        devnull = os.open(os.devnull, os.O_WRONLY)
        out = os.open(command_output, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(out, 1)
        os.dup2(devnull, 2)
        os.execv(command[0], command)
    _, status, usage = os.wait4(pid, 0)
    wall = time.perf_counter() - start
    # 3: the fit is not trustworthy (gyro-only steps on the nominal rpm: the gains beyond their
    # tolerance), but made and printed: what is timed here.
    if os.waitstatus_to_exitcode(status) not in (0, 3):
        sys.exit(f"{' '.join(command)} failed with {os.waitstatus_to_exitcode(status)}")
    with open(command_output) as f:
        out = f.read()
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0, out


def plan_file(directory, seconds):
    """The seed's nine steps (plan seed) with every step lasting `seconds`."""
    text = subprocess.run([gyrocal, "plan", "show", "--plan", "seed"], check=True, capture_output=True,
                          text=True).stdout
    path = os.path.join(directory, f"plan-{seconds:g}s.toml")
    with open(path, "w") as f:
        f.write(text.replace("duration_s = 20\n", f"duration_s = {seconds:g}\n"))
    return path


def record(directory, rate_hz, seconds):
    plan = plan_file(directory, seconds)
    session = os.path.join(directory, f"recorded-{rate_hz:g}-{seconds:g}")
    made = subprocess.run([gyrocal, "run", "--plan", plan, "--session", session, "--source",
                           f"sim,rate_hz={rate_hz:g},accel=0,mag=0,temp=0,seed=3"],
                          capture_output=True)
    if made.returncode not in (0, 3):  # 3: recorded and fitted, the gains beyond tolerance
        sys.exit(f"recording the steps failed: {made.stderr.decode(errors='replace')}")
    return plan, os.path.join(session, "steps")


def best(runs):
    return min(runs, key=lambda r: r[0])


def main():
    global gyrocal, command_output
    gyrocal = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build/gyrocal")
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    cases = [(1000, 400), (20000, 20), (1000, 100)]
    rows, missed = [], []
    with tempfile.TemporaryDirectory(prefix="gyrocal-bench-") as tmp:
        command_output = os.path.join(tmp, "out")
        for rate_hz, seconds in cases:
            plan, steps = record(tmp, rate_hz, seconds)
            samples = int(STEPS * rate_hz * seconds)
            ours, theirs = [], []
            for i in range(repeats):  # alternated, so that both see the same machine
                session = os.path.join(tmp, f"session-{rate_hz:g}-{seconds:g}-{i}")
                ours.append(run_measured([gyrocal, "run", "--source", "replay:" + steps, "--plan", plan,
                                          "--session", session, "--json"]))
                theirs.append(run_measured([PYTHON, os.path.join(HERE, "pandas_fit.py"), steps, plan]))
            g, p = best(ours), best(theirs)
            fit, linear = json.loads(g[3]), json.loads(p[3])
            # Both fits read the same data: their gains agree within gyrocal's standard error.
            gain_difference = max(abs(fit["gain"][i] - linear["A"][i][i]) / fit["std"]["gain"][i]
                                  for i in range(3))
            rows.append((rate_hz, seconds, samples, g, p, gain_difference))
    print(f"gyrocal run (replay, whole process) against pandas + numpy, best of {repeats}, "
          f"{os.cpu_count()} cores")
    print(f"{'rate':>8} {'steps':>9} {'samples':>8} | {'gyrocal wall (CPU)':>19} {'M/s wall':>8} "
          f"{'peak MB':>7} | {'pandas wall (CPU)':>18} {'peak MB':>7} | {'ratio':>5} | {'Δgain/σ':>7}")
    for rate_hz, seconds, samples, g, p, gain_difference in rows:
        ratio = p[0] / g[0]
        rate = samples / g[0] / 1e6
        print(f"{rate_hz / 1000:>6g} kHz {STEPS} x {seconds:>3g} s {samples / 1e6:>6.2f} M | "
              f"{g[0]:>7.2f} s ({g[1]:>5.2f} s) {rate:>8.1f} {g[2]:>7.0f} | "
              f"{p[0]:>6.2f} s ({p[1]:>5.2f} s) {p[2]:>7.0f} | {ratio:>4.1f}x | {gain_difference:>7.2f}")
        if seconds * rate_hz >= 400_000:  # the target's cases: 3.6 M samples
            if ratio < 3:
                missed.append(f"{rate_hz:g} Hz: {ratio:.1f}x faster, the target is 3x")
            if rate < 5:
                missed.append(f"{rate_hz:g} Hz: {rate:.1f} M samples/s of wall time, the target is 5")
    flat = [r for r in rows if r[0] == 1000]
    print(f"memory at 1 kHz: {flat[-1][3][2]:.0f} MB for {flat[-1][1]:g} s steps, "
          f"{flat[0][3][2]:.0f} MB for {flat[0][1]:g} s steps (four times as long)")
    for m in missed:
        print("target missed: " + m)
    sys.exit(1 if missed else 0)


main()
