"""Shared helpers: the real data beside the repository (../shared/data) and the `handeye` command.

A test that needs either skips when it is absent, and fails when it is absent under CI=true.
"""

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data"


def _missing(what):
    if os.environ.get("CI") == "true":
        pytest.fail(f"{what} is missing under CI=true")
    pytest.skip(f"{what} is missing")


def shared_data(name):
    """The folder of a real data set, or skip (fail under CI=true)."""
    d = DATA / name
    if not d.is_dir():
        _missing(str(d))
    return d


def cli():
    """The `handeye` command: $HANDEYE_CLI, the workspace's build, or PATH."""
    for c in [os.environ.get("HANDEYE_CLI"), ROOT / "target/debug/handeye", ROOT / "target/release/handeye"]:
        if c and pathlib.Path(c).is_file():
            return str(c)
    found = shutil.which("handeye")
    if found is None:
        _missing("the handeye command (cargo build -p handeye-cli)")
    return found


def cli_json(*args, cwd=None):
    """The command's --json output, parsed; fails with its stderr on a non-zero exit."""
    p = subprocess.run([cli(), *args], capture_output=True, text=True, cwd=cwd)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def rotation_angle_deg(ra, rb):
    """The angle between two rotations, degrees (the norm of log(Raᵀ·Rb), via atan2)."""
    r = np.asarray(ra).T @ np.asarray(rb)
    s = np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2
    c = (np.trace(r) - 1) / 2
    return np.degrees(np.arctan2(s, c))


def moveit_samples():
    """MoveIt's 50 eye-to-hand pairs: (base_from_flange, camera_from_target) 4×4, metres."""
    d = shared_data("moveit-pose-samples")
    pairs = json.loads((d / "pose_samples.json").read_text())
    return [np.array(p[0], float) for p in pairs], [np.array(p[1], float) for p in pairs]


def _visp_vector(path):
    rows = [line.strip() for line in path.read_text().splitlines() if line.strip().startswith("- [")]
    return np.array([float(r[3:-1]) for r in rows])


def visp_franka():
    """ViSP's Franka eye-in-hand stations: base_from_flange (ViSP's poses) and camera_from_target
    (OpenCV 5.1's board poses, opencv-5.1-board-poses.json), 4×4, metres."""
    import cv2

    d = shared_data("visp-franka-eye-in-hand")
    boards = json.loads((d / "opencv-5.1-board-poses.json").read_text())
    robot, camera = [], []
    for n in range(1, 9):
        v = _visp_vector(d / f"franka_pose_rPe_{n}.yaml")
        b = boards[f"franka_pose_cPo_{n}"]
        robot.append(homogeneous(cv2.Rodrigues(v[3:])[0], v[:3]))
        camera.append(homogeneous(cv2.Rodrigues(np.array(b["thetau"]))[0], np.array(b["t"])))
    return robot, camera


def homogeneous(r, t):
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = np.ravel(t)
    return m
