"""Write OpenCV 5.1's corners of ../shared/data/opencv-left as a handeye corner file.

Usage: python tools/golden/opencv_left_corner_file.py ../shared/data/opencv-left/opencv-5.1-corners.json OUT.json

OpenCV orders the 9 × 6 corners row-major with x fastest; each corner gets the label
(i mod 9, i div 9), so board point (col·30, row·30, 0) mm is OpenCV's object point.
"""
import json
import sys


def main(src, out):
    d = json.load(open(src))
    cols, rows = d["pattern_size_cols_rows"]
    w, h = d["image_size_wh"]
    images = []
    for name, pts in sorted(d["images"].items()):
        images.append({
            "path": name,
            "found": True,
            "complete": True,
            "width": w,
            "height": h,
            "corners": pts,
            "labels": [[i % cols, i // cols] for i in range(len(pts))],
        })
    doc = {
        "board": f"chessboard:{cols}x{rows}:30mm",
        "source": "OpenCV 5.1 corners of ../shared/data/opencv-left (" + d["detector"] + ")",
        "images": images,
    }
    json.dump(doc, open(out, "w"), indent=1)


if __name__ == "__main__":
    main(*sys.argv[1:3])
