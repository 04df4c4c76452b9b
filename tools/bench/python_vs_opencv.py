#!/usr/bin/env python3
"""handeye.calibrate_hand_eye against cv2.calibrateHandEye on MoveIt's 50 real pairs, in the same
process (docs/benchmarks.md, "Python"). Not a test: it prints the median of repeated calls.

    python tools/bench/python_vs_opencv.py [--repeat 20]

Needs the package installed (`pip install .`), numpy and opencv-python-headless, and the data in
../shared/data/moveit-pose-samples beside the repository.
"""

import argparse
import json
import pathlib

import cv2
import numpy as np

from timing import median_ms

import handeye

ROOT = pathlib.Path(__file__).resolve().parents[2]


def lists():
    pairs = json.loads((ROOT.parent / "shared/data/moveit-pose-samples/pose_samples.json").read_text())
    robot = [np.linalg.inv(np.array(p[0])) for p in pairs]  # eye-to-hand: base2gripper
    camera = [np.array(p[1]) for p in pairs]
    return [m[:3, :3] for m in robot], [m[:3, 3:] for m in robot], [m[:3, :3] for m in camera], [m[:3, 3:] for m in camera]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=20)
    a = p.parse_args()
    args = lists()
    print(f"{len(args[0])} pairs; median of {a.repeat} calls, ms")
    print(f"{'method':<12}{'handeye':>10}{'cv2':>10}")
    for name in ["TSAI", "PARK", "HORAUD", "ANDREFF", "DANIILIDIS"]:
        m = getattr(cv2, f"CALIB_HAND_EYE_{name}")
        ours = median_ms(lambda: handeye.calibrate_hand_eye(*args, method=m, units="m"), a.repeat)
        theirs = median_ms(lambda: cv2.calibrateHandEye(*args, method=m), a.repeat)
        print(f"{name.lower():<12}{ours:>10.2f}{theirs:>10.2f}")


if __name__ == "__main__":
    main()
