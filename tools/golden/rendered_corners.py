"""Rendered chessboard scenes with exact corners, and OpenCV 5.1's corner accuracy and speed on them.

Run by hand (never in CI): pip install opencv-python-headless numpy; python3 tools/golden/rendered_corners.py
Writes crates/handeye/tests/data/rendered_corners.json: for each scene its parameters (image size,
board, homography from board corner units to pixels, blur, noise) -- the Rust tests render the same
scene from these numbers with their own renderer (tests/common/render.rs) -- and OpenCV's RMS corner
error over 8 noise draws for findChessboardCorners + cornerSubPix(11x11) and findChessboardCornersSB,
plus OpenCV's detection times per image on this machine (opencv-left and the 5 MP scene).

Rendering (same in Rust): pixel (x, y) covers [x-0.5, x+0.5]^2; corner (c, r) of
the board is at board coordinates (c, r); 8x8 supersampling; square (sx, sy), sx in 0..=cols, covers [sx-1, sx] x [sy-1, sy]
and is dark (30) iff sx + sy is even, light (220) otherwise; one light square of margin around the
squares, grey (120) beyond. Then a Gaussian blur (sigma px), Gaussian noise (sigma grey levels),
rounding to 8 bits.
"""
import json
import pathlib
import time

import cv2
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "crates/handeye/tests/data/rendered_corners.json"
DATA = ROOT.parent / "shared/data"


def homography(width, height, cols, rows, square_px, tilt_x_deg, tilt_y_deg, roll_deg):
    """Board corner units -> pixels: a camera of focal f looking at the board centre."""
    f = 1.2 * width
    K = np.array([[f, 0, width / 2 - 0.37], [0, f, height / 2 + 0.21], [0, 0, 1.0]])
    ax, ay, az = np.radians([tilt_x_deg, tilt_y_deg, roll_deg])
    Rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    Ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    Rz = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
    R = Rx @ Ry @ Rz
    z = f / square_px  # one board unit spans square_px pixels at the centre
    centre = np.array([(cols - 1) / 2, (rows - 1) / 2, 0.0])
    t = np.array([0.0, 0.0, z]) - R @ centre
    H = K @ np.column_stack([R[:, 0], R[:, 1], t])
    return H / H[2, 2]


def render(scene, rng):
    w, h = scene["width"], scene["height"]
    cols, rows = scene["cols"], scene["rows"]
    H = np.array(scene["homography"])
    Hi = np.linalg.inv(H)
    k = 8
    img = np.empty((h, w))
    step = 32  # rows per chunk, to bound memory at 5 MP
    for y0 in range(0, h, step):
        y1 = min(h, y0 + step)
        ys, xs = np.mgrid[y0 * k:y1 * k, 0:w * k].astype(np.float64)
        u = xs / k - 0.5 + 0.5 / k
        v = ys / k - 0.5 + 0.5 / k
        X = Hi[0, 0] * u + Hi[0, 1] * v + Hi[0, 2]
        Y = Hi[1, 0] * u + Hi[1, 1] * v + Hi[1, 2]
        W = Hi[2, 0] * u + Hi[2, 1] * v + Hi[2, 2]
        X, Y = X / W, Y / W
        sx = np.floor(X + 1.0)
        sy = np.floor(Y + 1.0)
        inside = (sx >= 0) & (sy >= 0) & (sx <= cols) & (sy <= rows)
        margin = (sx >= -1) & (sy >= -1) & (sx <= cols + 1) & (sy <= rows + 1)
        chunk = np.full(X.shape, 120.0)
        chunk[margin] = 220.0
        dark = inside & (((sx + sy) % 2) == 0)
        chunk[inside] = 220.0
        chunk[dark] = 30.0
        img[y0:y1] = chunk.reshape(y1 - y0, k, w, k).mean(axis=(1, 3))
    if scene["blur_sigma"] > 0:
        img = cv2.GaussianBlur(img, (0, 0), scene["blur_sigma"])
    img = img + rng.normal(0.0, scene["noise_sigma"], img.shape)
    return np.clip(np.round(img), 0, 255).astype(np.uint8)


def exact_corners(scene):
    H = np.array(scene["homography"])
    pts = []
    for r in range(scene["rows"]):
        for c in range(scene["cols"]):
            p = H @ np.array([c, r, 1.0])
            pts.append(p[:2] / p[2])
    return np.array(pts)


def corner_error(found, exact):
    """RMS distance, each found corner matched to the nearest exact one (order-free)."""
    d = np.linalg.norm(found[:, None, :] - exact[None, :, :], axis=2).min(axis=1)
    return float(np.sqrt(np.mean(d ** 2)))


def classic(img, size):
    ok, c = cv2.findChessboardCorners(img, size, cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
    if not ok:
        return None
    c = cv2.cornerSubPix(img, c, (5, 5), (-1, -1), (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 1e-3))
    return c.reshape(-1, 2)


def sb(img, size):
    ok, c = cv2.findChessboardCornersSB(img, size, cv2.CALIB_CB_EXHAUSTIVE | cv2.CALIB_CB_ACCURACY)
    return c.reshape(-1, 2) if ok else None


def scene(name, width, height, cols, rows, square_px, tilt_x, tilt_y, roll, blur, noise):
    s = dict(name=name, width=width, height=height, cols=cols, rows=rows, blur_sigma=blur, noise_sigma=noise)
    s["homography"] = homography(width, height, cols, rows, square_px, tilt_x, tilt_y, roll).tolist()
    return s


def median_time(fn, img, size, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn(img, size)
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def main():
    cv2.setNumThreads(1)
    scenes = [
        scene("clean", 640, 480, 9, 6, 45.0, 20.0, -12.0, 7.0, 0.8, 1.0),
        scene("tilted", 640, 480, 9, 6, 40.0, 50.0, 10.0, -5.0, 1.0, 3.0),
        scene("noisy", 640, 480, 9, 6, 45.0, 15.0, 20.0, 3.0, 1.5, 8.0),
        scene("5mp", 2592, 1944, 13, 9, 130.0, 25.0, -15.0, 4.0, 1.2, 3.0),
    ]
    draws = 8
    for s in scenes:
        exact = exact_corners(s)
        size = (s["cols"], s["rows"])
        n = draws if s["name"] != "5mp" else 2
        for label, fn in [("opencv_classic_subpix", classic), ("opencv_sb", sb)]:
            errors, misses = [], 0
            for seed in range(n):
                img = render(s, np.random.default_rng(seed))
                found = fn(img, size)
                if found is None:
                    misses += 1
                else:
                    errors.append(corner_error(found, exact))
            s[label] = {"rms_px": float(np.sqrt(np.mean(np.square(errors)))) if errors else None, "misses": misses, "draws": n}
        img = render(s, np.random.default_rng(0))
        if s["name"] == "5mp":
            s["opencv_time_s"] = {
                "classic_subpix": median_time(classic, img, size, 5),
                "sb": median_time(sb, img, size, 3),
            }
        print(s["name"], s["opencv_classic_subpix"], s["opencv_sb"])

    left = sorted((DATA / "opencv-left").glob("left*.jpg"))
    timing = {}
    if left:
        imgs = [cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in left]
        for label, fn in [("classic_subpix", classic), ("sb", sb)]:
            per = [median_time(fn, im, (9, 6), 5 if label == "classic_subpix" else 2) for im in imgs]
            timing[label] = float(np.median(per))
    doc = {
        "generator": "tools/golden/rendered_corners.py",
        "opencv_version": cv2.__version__,
        "classic": "findChessboardCorners(ADAPTIVE_THRESH|NORMALIZE_IMAGE) + cornerSubPix(11x11, EPS|MAX_ITER 30, 1e-3)",
        "sb": "findChessboardCornersSB(EXHAUSTIVE|ACCURACY)",
        "threads": 1,
        "scenes": scenes,
        "opencv_left_median_time_s": timing,
    }
    OUT.write_text(json.dumps(doc, indent=1) + "\n")
    print("wrote", OUT, timing)


if __name__ == "__main__":
    main()
