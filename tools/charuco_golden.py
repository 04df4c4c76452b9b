"""Golden ChArUco corners from OpenCV's cv2.aruco.CharucoDetector (default parameters).

Writes crates/handeye/tests/data/charuco_opencv.json: for each real image, the board, the ids
and corners (px, OpenCV's convention: origin at the centre of the top-left pixel) and the marker
ids OpenCV found. Run from the repository root with a venv holding opencv-python-headless 5.x:

    python tools/charuco_golden.py
"""

import json
import pathlib

import cv2

DATA = pathlib.Path("../shared/data")
BOARDS = {
    # ric-charuco-targets README: CharucoBoard((5, 7), 0.02, 0.01, DICT_6X6_250).
    "ric": ((5, 7), 20.0, 10.0, "DICT_6X6_250"),
    # MoveIt Calibration's charuco test: squares 80 px, markers 50 px, marker 17.6 mm.
    "moveit": ((5, 7), 28.16, 17.6, "DICT_5X5_250"),
}
IMAGES = [
    ("ric-charuco-targets/charuco_unobscured.jpg", "ric"),
    ("ric-charuco-targets/charuco_obscured.jpg", "ric"),
    ("ric-charuco-targets/charuco_one_corner.jpg", "ric"),
    ("moveit-pose-samples/test_charuco_board_detection.jpg", "moveit"),
]


def spec(board):
    (c, r), square, marker, dictionary = board
    return f"charuco:{c}x{r}:{square}mm:{marker}mm:{dictionary}"


def detect(path, board):
    (c, r), square, marker, dictionary = board
    d = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary))
    b = cv2.aruco.CharucoBoard((c, r), square, marker, d)
    gray = cv2.imread(str(DATA / path), cv2.IMREAD_GRAYSCALE)
    corners, ids, _, marker_ids = cv2.aruco.CharucoDetector(b).detectBoard(gray)
    ids = [] if ids is None else [int(i) for i in ids.ravel()]
    corners = [] if corners is None else [[float(x), float(y)] for x, y in corners.reshape(-1, 2)]
    markers = [] if marker_ids is None else sorted(int(i) for i in marker_ids.ravel())
    order = sorted(range(len(ids)), key=lambda k: ids[k])
    return {
        "path": path,
        "board": spec(board),
        "ids": [ids[k] for k in order],
        "corners": [corners[k] for k in order],
        "markers": markers,
    }


def main():
    out = {
        "detector": f"OpenCV {cv2.__version__} cv2.aruco.CharucoDetector, default parameters",
        "images": [detect(p, BOARDS[b]) for p, b in IMAGES],
    }
    target = pathlib.Path("crates/handeye/tests/data/charuco_opencv.json")
    target.write_text(json.dumps(out, indent=1) + "\n")
    for im in out["images"]:
        print(im["path"], len(im["ids"]), "corners")


if __name__ == "__main__":
    main()
