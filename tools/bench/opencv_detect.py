"""OpenCV's chessboard detection times on this machine, for the README's Speed table.

Run by hand (never by tests): pip install opencv-python-headless numpy; python3 tools/bench/opencv_detect.py
Times, on one thread (cv2.setNumThreads(1)), per image:
  - classic: findChessboardCorners(ADAPTIVE_THRESH|NORMALIZE_IMAGE) + cornerSubPix(11x11, EPS|MAX_ITER 30, 1e-3)
    (the same calls as tools/golden/rendered_corners.py),
  - sb: findChessboardCornersSB with no flags, with ACCURACY, and with EXHAUSTIVE|ACCURACY (the flags
    whose accuracy tools/golden/rendered_corners.py measured),
on the 13 opencv-left images (640x480) and on the rendered 5 MP scene of tests/data/rendered_corners.json.
Each image is timed REPEAT times and the median kept; the figures are the median and the mean over
the images (criterion's opencv-left figure is a mean: it times the 13 images together).
The machine is shared: run it when it is quiet, or twice.
"""
import json
import pathlib
import statistics
import sys
import time

import cv2
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared/data"
sys.path.insert(0, str(ROOT / "tools/golden"))
from rendered_corners import classic, render  # noqa: E402  (the same detector calls and renderer)

REPEAT = int(sys.argv[1]) if len(sys.argv) > 1 else 15


def sb_with(flags):
    def run(img, size):
        ok, c = cv2.findChessboardCornersSB(img, size, flags)
        return c.reshape(-1, 2) if ok else None
    return run


METHODS = {
    "classic_subpix": classic,
    "sb": sb_with(0),
    "sb_accuracy": sb_with(cv2.CALIB_CB_ACCURACY),
    "sb_exhaustive_accuracy": sb_with(cv2.CALIB_CB_EXHAUSTIVE | cv2.CALIB_CB_ACCURACY),
}


def median_time(fn, img, size, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        found = fn(img, size)
        times.append(time.perf_counter() - t)
    return statistics.median(times), found is not None


def main():
    cv2.setNumThreads(1)
    out = {"opencv_version": cv2.__version__, "threads": 1, "repeat": REPEAT}
    left = sorted((DATA / "opencv-left").glob("left*.jpg"))
    imgs = [cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in left]
    for name, fn in METHODS.items():
        runs = [median_time(fn, im, (9, 6), REPEAT if name == "classic_subpix" else max(3, REPEAT // 5)) for im in imgs]
        per = [t for t, _ in runs]
        out[f"opencv_left_{name}_ms"] = 1e3 * statistics.median(per)
        out[f"opencv_left_{name}_mean_ms"] = 1e3 * statistics.mean(per)
        out[f"opencv_left_{name}_found"] = sum(ok for _, ok in runs)
        print(f"opencv-left {name}: median {1e3 * statistics.median(per):.2f} ms per image, "
              f"mean {1e3 * statistics.mean(per):.2f} (min {1e3 * min(per):.2f}, max {1e3 * max(per):.2f}), found {sum(ok for _, ok in runs)}/{len(imgs)}")
    golden = json.loads((ROOT / "crates/handeye/tests/data/rendered_corners.json").read_text())
    scene = next(s for s in golden["scenes"] if s["name"] == "5mp")
    img = render(scene, np.random.default_rng(0))
    size = (scene["cols"], scene["rows"])
    for name, fn in METHODS.items():
        t, ok = median_time(fn, img, size, 5 if name == "classic_subpix" else 3)
        out[f"5mp_{name}_ms"] = 1e3 * t
        print(f"5 MP rendered {name}: {1e3 * t:.1f} ms (found: {ok})")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
