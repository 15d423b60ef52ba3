#!/usr/bin/env python3
"""Python eyeinhand.calibrate vs the same library call timed inside C++, on 240 points (the report's
6 x 8 disks at 5 depths, rr0994 camera, uniform noise of +-0.5 px): one run, interleaved rounds, the
median process CPU time per call of each (time.process_time and CLOCK_PROCESS_CPUTIME_ID: the
machine's load moves wall time, not CPU time) and their ratio.

usage: PYTHONPATH=build/python python3 bench/python_calibrate_bench.py [--rounds 15] [--calls 20]
"""
import argparse
import statistics
import time

import numpy as np

import eyeinhand


def scene(seed=1):
    rows, cols = np.mgrid[0:6, 0:8]
    grid = np.c_[cols.ravel() * 32.0 - 112.0, rows.ravel() * 32.0 - 80.0]
    obj = np.vstack([np.c_[grid, np.full(48, z)] for z in (0, 50, 100, 150, 200)])
    a, b, c = np.radians([10.0, -8.0, 5.0])
    rv = np.array([a, b, c])
    angle = np.linalg.norm(rv)
    k = rv / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    rot = np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx
    truth = eyeinhand.Camera("rr0994", 256, 256, [400.0, 500.0, 121.0, 141.0, 2e-7])
    img = truth.project(obj @ rot.T + [5.0, -3.0, 900.0])
    img += np.random.default_rng(seed).uniform(-0.5, 0.5, img.shape)
    return [(obj, img)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=31)
    ap.add_argument("--calls", type=int, default=50)
    args = ap.parse_args()
    views = scene()
    eyeinhand.calibrate(views, 256, 256)  # warm up
    py_times, cpp_times = [], []
    for _ in range(args.rounds):
        start = time.process_time()
        for _ in range(args.calls):
            eyeinhand.calibrate(views, 256, 256)
        py_times.append((time.process_time() - start) / args.calls)
        cpp_times.append(eyeinhand._calibrate_seconds_in_cpp(views, 256, 256, "rr0994", args.calls))
    py, cpp = statistics.median(py_times), statistics.median(cpp_times)
    print(f"points: {len(views[0][0])}, rounds: {args.rounds} x {args.calls} calls")
    print(f"python eyeinhand.calibrate (numpy in, Calibration out)   : {py * 1e6:.1f} us/call")
    print(f"C++ CalibrateCamera alone (same views):                      {cpp * 1e6:.1f} us/call")
    print(f"ratio python / C++: {py / cpp:.3f} (goal <= 1.10)")


if __name__ == "__main__":
    main()
