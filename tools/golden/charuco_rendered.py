"""OpenCV's ChArUco corners on the rendered views of crates/handeye/tests/charuco_rendered.rs.

Renders nothing itself: the Rust test writes its views (fixed seeds) as PNG when asked, this script
runs OpenCV's cv2.aruco.CharucoDetector (default parameters) on them and writes
crates/handeye/tests/data/charuco_rendered_opencv.json: per view its mean grey level (the test checks
that it still renders the same images) and OpenCV's ids and corners (px, origin at the centre of the
top-left pixel, as ours). Run by hand from the repository root (never in CI), with a venv holding
opencv-python-headless:

    HANDEYE_WRITE_CHARUCO_IMAGES=/tmp/charuco_views cargo test --workspace --test charuco_rendered
    python tools/golden/charuco_rendered.py /tmp/charuco_views
"""

import json
import pathlib
import sys

import cv2

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "crates/handeye/tests/data/charuco_rendered_opencv.json"
# The test's board: charuco:7x5:30mm:18mm:DICT_6X6_250 (7 x 5 squares).
BOARD = ((7, 5), 30.0, 18.0, cv2.aruco.DICT_6X6_250)


def detect(path):
    (c, r), square, marker, dictionary = BOARD
    board = cv2.aruco.CharucoBoard((c, r), square, marker, cv2.aruco.getPredefinedDictionary(dictionary))
    gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    corners, ids, _, _ = cv2.aruco.CharucoDetector(board).detectBoard(gray)
    ids = [] if ids is None else [int(i) for i in ids.ravel()]
    corners = [] if corners is None else [[float(x), float(y)] for x, y in corners.reshape(-1, 2)]
    order = sorted(range(len(ids)), key=lambda k: ids[k])
    return {
        "image": path.name,
        "mean_grey": float(gray.mean()),
        "ids": [ids[k] for k in order],
        "corners": [corners[k] for k in order],
    }


def main():
    folder = pathlib.Path(sys.argv[1])
    views = sorted(folder.glob("view*.png"), key=lambda p: int(p.stem[4:]))
    out = {
        "detector": f"OpenCV {cv2.__version__} cv2.aruco.CharucoDetector, default parameters",
        "board": "charuco:7x5:30mm:18mm:DICT_6X6_250",
        "views": [detect(p) for p in views],
    }
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    for v in out["views"]:
        print(v["image"], len(v["ids"]), "corners")


if __name__ == "__main__":
    main()
