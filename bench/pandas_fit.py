#!/usr/bin/python3
"""The comparison for bench/run_vs_pandas.py: what a short pandas + numpy script does with a
replay directory. It reads each step's CSV (gx, gy, gz), averages it, and solves the linear
model w_meas = A·w + b by least squares against the plan's nominal rates; no checks, no
uncertainty, no session. Prints A and b as JSON. Usage: pandas_fit.py DIR PLAN.toml"""
import json
import os
import sys
import tomllib

import numpy as np
import pandas as pd


def unit(axis):
    e = np.zeros(3)
    e["xyz".index(axis[-1])] = -1.0 if axis.startswith("-") else 1.0
    return e


def main():
    directory, plan_path = sys.argv[1], sys.argv[2]
    with open(plan_path, "rb") as f:
        plan = tomllib.load(f)
    table = plan["turntable"]
    sign = -1.0 if table.get("direction", "cw") == "cw" else 1.0
    rates, means = [], []
    for step in plan["step"]:
        frame = pd.read_csv(os.path.join(directory, step["id"] + ".csv"), usecols=["gx", "gy", "gz"])
        means.append(frame.to_numpy().mean(axis=0))
        tilt = np.radians(step["tilt_deg"])
        up = np.cos(tilt) * unit(step["principal"]) + np.sin(tilt) * unit(step["secondary"])
        rpm = 0.0 if step.get("role") == "static" else step.get("rpm", table["rpm"])
        rates.append(sign * rpm * 6.0 * up)
    design = np.column_stack([np.array(rates), np.ones(len(rates))])
    solution, *_ = np.linalg.lstsq(design, np.array(means), rcond=None)
    print(json.dumps({"A": solution[:3].T.tolist(), "b": solution[3].tolist()}))


main()
