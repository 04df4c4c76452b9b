"""Every result type survives to_json → from_json unchanged."""

import numpy as np

import handeye
from conftest import shared_data
from test_against_cli import project  # noqa: F401  (the fixture)


def same(cls, r):
    back = cls.from_json(r.to_json())
    assert back == r
    assert back.to_json() == r.to_json()


def test_hand_eye_results(tmp_path):
    f = shared_data("moveit-pose-samples") / "pose_samples.json"
    for method in ["nonlinear", "all"]:
        same(handeye.HandEyeResult, handeye.solve_axxb(f, format="moveit", setup="eye_to_hand", method=method))
    same(handeye.HandEyeResult, handeye.solve_axyb(f, format="moveit", setup="eye_to_hand", method="li"))


def test_run_result(project):  # noqa: F811
    same(handeye.RunResult, handeye.run(project))


def test_camera_calibration():
    d = shared_data("visp-franka-eye-in-hand")
    images = [str(d / f"franka_image-{n}.png") for n in range(1, 9)]
    same(handeye.CameraCalibration, handeye.calibrate_camera(images, board="chessboard:9x6:23.6mm"))


def test_transform():
    t = handeye.Transform.from_rotvec([0.1, 0.2, 0.3], [1.0, 2.0, 3.0], "base", "camera", units="m")
    back = handeye.Transform.from_json(t.to_json())
    assert back.to_json() == t.to_json() and back.units == "m"
    assert np.array_equal(back.matrix, t.matrix)
