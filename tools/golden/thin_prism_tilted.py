"""Goldens of OpenCV's thin-prism (12 coefficients) and tilted (14) camera models.

Usage (by hand, never in CI), from the repository root, with a venv holding numpy and
opencv-python-headless:

    python tools/golden/thin_prism_tilted.py ../shared/data/opencv-left

Writes crates/handeye/tests/data/opencv_thin_prism_tilted.json:

* `projections`: cv2.projectPoints of fixed 3-D points (camera frame, mm; rvec = tvec = 0)
  through a fixed 12- and 14-coefficient camera, px.
* `calibrations`: cv2.calibrateCameraExtended on OpenCV's corners of opencv-left
  (`opencv-5.1-corners.json`; board points (col·30, row·30, 0) mm in OpenCV's row-major order)
  with CALIB_RATIONAL_MODEL | CALIB_THIN_PRISM_MODEL (all 12 free: handeye's `thin_prism`) and
  that | CALIB_TILTED_MODEL (all 14: `tilted`), criteria COUNT+EPS, 1000, 1e-15. Per model: the
  RMS √(Σ‖r‖²/N) recomputed with cv2.projectPoints, K, the coefficients, the noise-only σ of
  calibrateCameraExtended (null where OpenCV states NaN), and per view, keyed by image, the RMS
  and the pose (Rodrigues rvec, tvec in mm).
"""
import json
import pathlib
import sys

import cv2
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "crates/handeye/tests/data/opencv_thin_prism_tilted.json"
NAMES = ["fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6",
         "s1", "s2", "s3", "s4", "tau_x", "tau_y"]

K = np.array([[536.07, 0.0, 342.37], [0.0, 536.02, 235.54], [0.0, 0.0, 1.0]])
THIN_PRISM = [-0.265, -0.0467, 0.00183, -0.000315, 0.2523, 0.011, -0.021, 0.031,
              0.0021, -0.0012, 0.0016, 0.0007]
TILTED = THIN_PRISM + [0.021, -0.033]


def points():
    """A 7 × 5 grid of points 500–800 mm away, up to 35° off the axis."""
    out = []
    for j in range(5):
        for i in range(7):
            z = 500.0 + 60.0 * ((i + 2 * j) % 6)
            out.append([(i - 3) * 0.11 * z, (j - 2) * 0.14 * z, z])
    return np.array(out, dtype=np.float64)


def projections():
    pts = points()
    out = {"points_mm": pts.tolist(), "camera_matrix": K.tolist(), "cameras": []}
    for name, d in [("thin_prism", THIN_PRISM), ("tilted", TILTED)]:
        uv, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), K, np.array(d))
        out["cameras"].append({"model": name, "dist_coeffs": d, "uv_px": uv.reshape(-1, 2).tolist()})
    return out


def calibrate(names, objects, images, size, flags):
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 1000, 1e-15)
    _, k, d, rvecs, tvecs, std, _, _ = cv2.calibrateCameraExtended(
        objects, images, size, None, None, flags=flags, criteria=criteria)
    total, n, per_view = 0.0, 0, {}
    for name, o, i, r, t in zip(names, objects, images, rvecs, tvecs):
        # In float64: projectPoints returns the type of its points.
        p, _ = cv2.projectPoints(o.astype(np.float64), r, t, k, d)
        sq = float(np.sum((p.reshape(-1, 2) - i.reshape(-1, 2).astype(np.float64)) ** 2))
        total += sq
        n += len(o)
        per_view[name] = (sq / len(o)) ** 0.5
    d = d.ravel()
    return {
        "rms_px": (total / n) ** 0.5,
        "fx": k[0, 0], "fy": k[1, 1], "cx": k[0, 2], "cy": k[1, 2],
        "dist_coeffs": d.tolist(),
        # OpenCV states a NaN σ where its covariance has a negative diagonal: written as null.
        "std_dev": {n: (v if np.isfinite(v) else None) for n, v in zip(NAMES, std.ravel()[: 4 + len(d)].tolist())},
        "per_view_rms_px": per_view,
        "poses": {n: {"rvec": r.ravel().tolist(), "tvec_mm": t.ravel().tolist()}
                  for n, r, t in zip(names, rvecs, tvecs)},
    }


def calibrations(folder):
    doc = json.load(open(folder / "opencv-5.1-corners.json"))
    cols, _ = doc["pattern_size_cols_rows"]
    square = doc["square_m"] * 1000.0
    names = sorted(doc["images"])
    objects, images = [], []
    for name in names:
        pts = doc["images"][name]
        objects.append(np.array([[(i % cols) * square, (i // cols) * square, 0.0] for i in range(len(pts))],
                                dtype=np.float32))
        images.append(np.array(pts, dtype=np.float32).reshape(-1, 1, 2))
    size = tuple(doc["image_size_wh"])
    base = cv2.CALIB_RATIONAL_MODEL | cv2.CALIB_THIN_PRISM_MODEL
    return {
        "corners": "../shared/data/opencv-left/opencv-5.1-corners.json",
        "square_mm": square,
        "criteria": "COUNT+EPS, 1000, 1e-15",
        "thin_prism": dict(flags="CALIB_RATIONAL_MODEL | CALIB_THIN_PRISM_MODEL",
                           **calibrate(names, objects, images, size, base)),
        "tilted": dict(flags="CALIB_RATIONAL_MODEL | CALIB_THIN_PRISM_MODEL | CALIB_TILTED_MODEL",
                       **calibrate(names, objects, images, size, base | cv2.CALIB_TILTED_MODEL)),
    }


def main():
    out = {
        "generator": "tools/golden/thin_prism_tilted.py",
        "opencv_version": cv2.__version__,
        "projections": projections(),
        "calibrations": calibrations(pathlib.Path(sys.argv[1])),
    }
    OUT.write_text(json.dumps(out, indent=1, allow_nan=False) + "\n")
    for m in ("thin_prism", "tilted"):
        c = out["calibrations"][m]
        print(m, "rms", c["rms_px"], "fx", c["fx"], "cx", c["cx"], "d", c["dist_coeffs"])


if __name__ == "__main__":
    main()
