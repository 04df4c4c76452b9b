"""Golden result of cv2.fisheye.calibrate on a corner file (the `handeye detect --json` format).

Usage: python tools/golden/fisheye_calibration.py CORNERS.json SQUARE_MM OUT.json

The golden file tests/data/fisheye_opencv_left.json was made from the corner file that
crates/handeye/tests/common/opencv_corners.rs writes from
../shared/data/opencv-left/opencv-5.1-corners.json (OpenCV's corners; the data stays outside
the repository).

Flags CALIB_RECOMPUTE_EXTRINSIC | CALIB_FIX_SKEW (OpenCV's documented fisheye calibration),
iterated to convergence (criteria COUNT+EPS, 1000 iterations, 1e-15). Board points are
(col·square, row·square, 0) mm from each corner's label, as handeye builds them; images are
keyed by path. The RMS is √(Σ‖r‖²/N) over all corners, recomputed here with
cv2.fisheye.projectPoints from the returned poses.
"""
import json
import sys

import cv2
import numpy as np


def main(corners_path, square_mm, out_path):
    doc = json.load(open(corners_path))
    square = float(square_mm)
    names, objects, images = [], [], []
    size = None
    cols = int(doc["board"].split(":")[1].split("x")[0])
    for im in doc["images"]:
        if not im.get("found"):
            continue
        labels = im.get("labels") or [(i % cols, i // cols) for i in range(len(im["corners"]))]
        names.append(im["path"])
        objects.append(np.array([[[c * square, r * square, 0.0]] for c, r in labels], dtype=np.float64))
        images.append(np.array([[p] for p in im["corners"]], dtype=np.float64))
        size = (im["width"], im["height"])
    flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 1000, 1e-15)
    rms, K, D, rvecs, tvecs = cv2.fisheye.calibrate(objects, images, size, None, None, flags=flags, criteria=criteria)
    total, n, per_view = 0.0, 0, {}
    for name, o, i, r, t in zip(names, objects, images, rvecs, tvecs):
        p, _ = cv2.fisheye.projectPoints(o, r, t, K, D)
        sq = float(np.sum((p - i) ** 2))
        total += sq
        n += len(o)
        per_view[name] = (sq / len(o)) ** 0.5
    out = {
        "generator": "tools/golden/fisheye_calibration.py",
        "opencv_version": cv2.__version__,
        "corners": corners_path,
        "square_mm": square,
        "flags": "CALIB_RECOMPUTE_EXTRINSIC | CALIB_FIX_SKEW",
        "criteria": "COUNT+EPS, 1000, 1e-15",
        "image_size_wh": list(size),
        "rms_px_returned": rms,
        "rms_px": (total / n) ** 0.5,
        "fx": K[0, 0],
        "fy": K[1, 1],
        "cx": K[0, 2],
        "cy": K[1, 2],
        "skew": K[0, 1],
        "D": [float(d) for d in D.ravel()],
        "per_view_rms_px": per_view,
        "camera_from_board": {
            name: {"rotvec": [float(x) for x in r.ravel()], "translation_mm": [float(x) for x in t.ravel()]}
            for name, r, t in zip(names, rvecs, tvecs)
        },
    }
    json.dump(out, open(out_path, "w"), indent=1)
    print(json.dumps({k: out[k] for k in ["rms_px_returned", "rms_px", "fx", "fy", "cx", "cy", "D"]}, indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:4])
