"""ChArUco detection time of OpenCV's cv2.aruco.CharucoDetector on 1600 x 1200 views, for
docs/benchmarks.md; the same images are then timed with handeye's detector by
`cargo run --release -p handeye --example detect_timing -- --board SPEC --dir DIR`.

Run by hand (never by tests), from the repository root, with a venv holding opencv-python-headless:

    python tools/bench/opencv_charuco.py /tmp/charuco_1600 [REPEAT]

Writes DIR/view00.png ... (if DIR holds no views yet): the board charuco:12x9:30mm:22mm:DICT_5X5_100
(OpenCV CharucoBoard((12, 9), 30, 22, DICT_5X5_100)) drawn by OpenCV at 8 px per mm, warped by a
seeded perspective homography into a 1600 x 1200 frame (tilts up to about 50 degrees, every third
view partly out of the frame), Gaussian blur (sigma 0.8 px) and noise (sigma 2 grey levels).
Then times CharucoDetector(board).detectBoard on one thread (cv2.setNumThreads(1)): each image
REPEAT times (default 15), the median kept; prints the median and the mean over the images and the
corners found per image.
"""

import pathlib
import statistics
import sys
import time

import cv2
import numpy as np

COLS, ROWS, SQUARE, MARKER = 12, 9, 30.0, 22.0
SPEC = "charuco:12x9:30mm:22mm:DICT_5X5_100"
SIZE = (1600, 1200)
VIEWS = 12
PX_PER_MM = 8


def board():
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_5X5_100)
    return cv2.aruco.CharucoBoard((COLS, ROWS), SQUARE, MARKER, dictionary)


def homography(rng, k):
    """Board pixels (PX_PER_MM per mm) to image pixels: a pinhole camera (f = 1400 px) looking at
    the board from a seeded distance, tilt and roll; every third view shifted partly out."""
    w, h = COLS * SQUARE, ROWS * SQUARE
    tilt = np.deg2rad(rng.uniform(0, 50))
    axis = rng.uniform(0, 2 * np.pi)
    roll = np.deg2rad(rng.uniform(-30, 30))
    rvec = tilt * np.array([np.cos(axis), np.sin(axis), 0.0])
    r_tilt, _ = cv2.Rodrigues(rvec)
    r_roll, _ = cv2.Rodrigues(np.array([0.0, 0.0, roll]))
    r = r_roll @ r_tilt
    depth = rng.uniform(450, 700)
    shift = np.array([rng.uniform(-60, 60), rng.uniform(-40, 40), 0.0])
    if k % 3 == 2:
        shift[0] += 0.8 * w * (1 if rng.uniform() < 0.5 else -1)
    t = np.array([0.0, 0.0, depth]) + shift - r @ np.array([w / 2, h / 2, 0.0])
    f = 1400.0
    k_mat = np.array([[f, 0, SIZE[0] / 2], [0, f, SIZE[1] / 2], [0, 0, 1]])
    scale = np.diag([1 / PX_PER_MM, 1 / PX_PER_MM, 1.0])
    hom = k_mat @ np.column_stack([r[:, 0], r[:, 1], t]) @ scale
    return hom / hom[2, 2]


def write_views(folder):
    folder.mkdir(parents=True, exist_ok=True)
    b = board()
    w, h = int(COLS * SQUARE * PX_PER_MM), int(ROWS * SQUARE * PX_PER_MM)
    flat = b.generateImage((w, h), marginSize=0, borderBits=1)
    rng = np.random.default_rng(1)
    for k in range(VIEWS):
        hom = homography(rng, k)
        img = cv2.warpPerspective(flat, hom, SIZE, flags=cv2.INTER_AREA, borderValue=200)
        img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), 0.8)
        img += rng.normal(0, 2.0, img.shape)
        cv2.imwrite(str(folder / f"view{k:02d}.png"), np.clip(img, 0, 255).astype(np.uint8))


def main():
    folder = pathlib.Path(sys.argv[1])
    repeat = int(sys.argv[2]) if len(sys.argv) > 2 else 15
    if not list(folder.glob("view*.png")):
        write_views(folder)
    cv2.setNumThreads(1)
    detector = cv2.aruco.CharucoDetector(board())
    per, found = [], []
    for path in sorted(folder.glob("view*.png")):
        gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            corners, ids, _, _ = detector.detectBoard(gray)
            times.append(time.perf_counter() - t)
        per.append(statistics.median(times))
        found.append(0 if ids is None else len(ids))
        print(f"{path.name}: {1e3 * per[-1]:.1f} ms, {found[-1]} corners")
    print(f"OpenCV {cv2.__version__} CharucoDetector, {SPEC}, {SIZE[0]}x{SIZE[1]}: median "
          f"{1e3 * statistics.median(per):.1f} ms per image, mean {1e3 * statistics.mean(per):.1f}; "
          f"corners {sum(found)} in all")


if __name__ == "__main__":
    main()
