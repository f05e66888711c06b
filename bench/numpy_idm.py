#!/usr/bin/env python3
"""The same 95-car IDM platoon as `platoon-lab bench` (paper scenario: standstill start, leader
to 38 km/h, 1500 s at dt = 0.1 s, per-car speed std over 300-1500 s), vectorised with numpy the
way researchers' scripts do it: one array operation per step over all cars. Prints
vehicle-updates per second as JSON, for the README's comparison.

    python3 bench/numpy_idm.py [--repeats 3]
"""
import argparse
import json
import time

import numpy as np


def run_idm(n=95, v_l=38 / 3.6, duration=1500.0, window=(300.0, 1500.0), dt=0.1):
    v_max, a_max, b, d0, T, L = 120 / 3.6, 0.6, 2.0, 1.5, 1.5, 5.0
    x = -np.arange(n) * (L + d0)
    v = np.zeros(n)
    s1 = np.zeros(n)
    s2 = np.zeros(n)
    count = 0
    sqrt_ab = 2 * np.sqrt(a_max * b)
    steps = int(duration / dt + 1e-9)
    for step in range(1, steps + 1):
        gap = x[:-1] - x[1:] - L
        vf = v[1:]
        dv = v[:-1] - vf
        s_star = d0 + vf * T - vf * dv / sqrt_ab
        a = a_max * (1 - (vf / v_max) ** 4 - (s_star / np.maximum(gap, 1e-6)) ** 2)
        v_new = vf + a * dt
        stop = v_new < 0
        x[1:] += np.where(stop, vf * vf / np.where(stop, -2 * a, 1.0), 0.5 * (vf + v_new) * dt)
        v[1:] = np.where(stop, 0.0, v_new)
        v0 = v[0]
        v1 = min(v0 + a_max * (1 - (v0 / v_max) ** 4) * dt, v_l)
        x[0] += 0.5 * (v0 + v1) * dt
        v[0] = v1
        t = step * dt
        if window[0] - 1e-9 <= t <= window[1] + 1e-9:
            s1 += v
            s2 += v * v
            count += 1
    mean = s1 / count
    return np.sqrt(np.maximum(s2 / count - mean * mean, 0)), steps * n


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    best = 0.0
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        std, updates = run_idm()
        best = max(best, updates / (time.perf_counter() - t0))
    print(json.dumps({"model": "idm", "implementation": f"numpy {np.__version__}",
                      "vehicle_updates_per_s": best, "std_car_95": float(std[-1])}))


if __name__ == "__main__":
    main()
