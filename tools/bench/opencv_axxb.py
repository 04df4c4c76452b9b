#!/usr/bin/env python3
"""OpenCV's calibrateHandEye (five methods) and calibrateRobotWorldHandEye (two) on MoveIt's 50
real eye-to-hand pairs: the OpenCV column of docs/benchmarks.md, "AX=XB and AX=YB". Not a test:
it prints the median of repeated calls, in milliseconds.

    python tools/bench/opencv_axxb.py [--repeat 50]

Needs numpy and opencv-python-headless, and the data in ../shared/data/moveit-pose-samples beside
the repository.
"""

import argparse
import json
import pathlib

import cv2
import numpy as np

from timing import median_ms

ROOT = pathlib.Path(__file__).resolve().parents[2]


def split(matrices):
    return [m[:3, :3] for m in matrices], [m[:3, 3:] for m in matrices]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=50)
    a = p.parse_args()
    pairs = json.loads((ROOT.parent / "shared/data/moveit-pose-samples/pose_samples.json").read_text())
    # Eye-to-hand: the flange's inverse pose (base2gripper) in the gripper2base slot.
    flange_from_base = split([np.linalg.inv(np.array(q[0])) for q in pairs])
    camera_from_target = split([np.array(q[1]) for q in pairs])
    print(f"{len(pairs)} pairs; OpenCV {cv2.__version__}; median of {a.repeat} calls, ms")
    for name in ["TSAI", "PARK", "HORAUD", "ANDREFF", "DANIILIDIS"]:
        m = getattr(cv2, f"CALIB_HAND_EYE_{name}")
        ms = median_ms(lambda: cv2.calibrateHandEye(*flange_from_base, *camera_from_target, method=m), a.repeat)
        print(f"calibrateHandEye {name.lower():<12}{ms:>8.2f}")
    for name in ["SHAH", "LI"]:
        m = getattr(cv2, f"CALIB_ROBOT_WORLD_HAND_EYE_{name}")
        ms = median_ms(
            lambda: cv2.calibrateRobotWorldHandEye(*camera_from_target, *flange_from_base, method=m), a.repeat
        )
        print(f"calibrateRobotWorldHandEye {name.lower():<6}{ms:>8.2f}")


if __name__ == "__main__":
    main()
