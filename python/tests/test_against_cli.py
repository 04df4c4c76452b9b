"""The object API against the `handeye` command on the same files: identical numbers."""

import json
import subprocess

import numpy as np
import pytest

import handeye
from conftest import cli, cli_json, shared_data


def test_solve_axxb_on_moveits_file_equals_the_command():
    f = shared_data("moveit-pose-samples") / "pose_samples.json"
    for method in ["park", "nonlinear"]:
        r = handeye.solve_axxb(f, format="moveit", setup="eye_to_hand", method=method)
        doc = cli_json("axxb", "--pairs", str(f), "--import", "moveit", "--setup", "eye_to_hand", "--method", method, "--json")
        mine = r.to_dict()
        for key in ["base_from_camera", "flange_from_target", "residuals", "checks", "rejected", "consistent"]:
            assert mine[key] == doc[key], (method, key)
        assert r.x.name == "base_from_camera" and r.x.units == "m"
        assert np.array_equal(r.x.matrix, np.array(doc["base_from_camera"]["matrix"]))
        assert set(r.residuals) == {p["id"] for p in doc["residuals"]["pairs"]}
    assert r.covariance.shape == (6, 6)
    assert np.all(np.linalg.eigvalsh(r.covariance) > 0)
    assert "base_from_camera" in repr(r)


def test_cross_validation_equals_the_commands():
    f = shared_data("moveit-pose-samples") / "pose_samples.json"
    for solve, command in [(handeye.solve_axxb, "axxb"), (handeye.solve_axyb, "axyb")]:
        r = solve(f, format="moveit", setup="eye_to_hand", cross_validate=4)
        doc = cli_json(command, "--pairs", str(f), "--import", "moveit", "--setup", "eye_to_hand", "--cross-validate=4", "--json")
        mine = r.to_dict()["cross_validation"]
        assert mine == doc["cross_validation"], command
        assert len(mine["halves"]) == 4
    assert "cross_validation" not in handeye.solve_axxb(f, format="moveit", setup="eye_to_hand").to_dict()


def test_solve_axyb_from_arrays_equals_the_file_route():
    f = shared_data("moveit-pose-samples") / "pose_samples.json"
    pairs = json.loads(f.read_text())
    robot = [np.array(p[0]) for p in pairs]
    camera = [np.array(p[1]) for p in pairs]
    ids = [f"pose_{k}" for k in range(len(pairs))]
    a = handeye.solve_axyb(robot, camera, ids=ids, setup="eye_to_hand", units="m", method="shah")
    b = handeye.solve_axyb(f, format="moveit", setup="eye_to_hand", method="shah")
    assert np.abs(a.x.matrix - b.x.matrix).max() < 1e-12
    assert sorted(a.residuals) == sorted(ids)


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    """A simulated project with corner files (no rendering), written by `handeye simulate`."""
    d = tmp_path_factory.mktemp("sim")
    subprocess.run([cli(), "simulate", "--corners", "0.01", "--out", str(d / "cell")], check=True, capture_output=True)
    return d / "cell" / "project.toml"


def test_run_equals_results_json_of_the_command(project, tmp_path):
    before = project.read_bytes()
    r = handeye.run(project)
    report = tmp_path / "report.html"
    subprocess.run([cli(), "run", str(project), "--out", str(tmp_path), "--report", str(report)],
                   check=True, capture_output=True)
    text = (tmp_path / "results.json").read_text()
    written = json.loads(text)
    assert r.to_json(pretty=True) == text  # byte for byte
    assert r.to_dict() == written
    # The report: the same page as the command's, thumbnails from the project's folder.
    r.report(tmp_path / "mine.html")
    assert (tmp_path / "mine.html").read_bytes() == report.read_bytes()
    handeye.report(tmp_path / "results.json", tmp_path / "from_file.html", images=project.parent)
    assert (tmp_path / "from_file.html").read_bytes() == report.read_bytes()
    with pytest.raises(handeye.InputError, match="the output is an input"):
        r.report(project)
    assert project.read_bytes() == before
    assert r.flange_from_camera.name == "flange_from_camera"
    assert np.array_equal(r.flange_from_camera.matrix, np.array(written["static"]["flange_from_camera"]["matrix"]))
    assert "RunResult(" in repr(r)


def test_detect_equals_the_command_on_vispss_images():
    d = shared_data("visp-franka-eye-in-hand")
    images = [str(d / f"franka_image-{n}.png") for n in (1, 5)]
    doc = cli_json("detect", "--board", "chessboard:9x6", *images, "--json")
    for path, entry in zip(images, doc["images"]):
        det = handeye.detect(path, board="chessboard:9x6")
        assert det.found and det.to_dict() == entry
        assert handeye.Detection.from_json(det.to_json()) == det
        assert det.corners.shape == (54, 2)
        assert np.array_equal(det.corners, np.array(entry["corners"]))
        assert list(det.ids) == list(range(54))
        # The same image as an array gives the same corners.
        import cv2

        a = handeye.detect(cv2.imread(path, cv2.IMREAD_GRAYSCALE), board="chessboard:9x6")
        assert np.array_equal(a.corners, det.corners)


def test_calibrate_camera_equals_the_command():
    d = shared_data("opencv-left")
    images = sorted(str(p) for p in d.glob("left*.jpg"))
    c = handeye.calibrate_camera(images, board="chessboard:9x6:30mm")
    doc = cli_json("intrinsics", "--board", "chessboard:9x6:30mm", *images, "--json")
    assert c.to_dict() == doc
    assert c.camera_matrix.shape == (3, 3) and c.rms_px == doc["rms_px"]
    # OpenCV 5.1 on the same images (shared/data/README.md): fx 536.073, RMS 0.409 px.
    print(repr(c))
    warped = handeye.calibrate_camera(images, board="chessboard:9x6:30mm", board_warp=True)
    doc = cli_json("intrinsics", "--board", "chessboard:9x6:30mm", *images, "--board-warp", "--json")
    assert warped.to_dict() == doc and doc["board_warp"]["extent_mm"] == [0.0, 240.0, 0.0, 150.0]
    assert "board_warp" not in c.to_dict()
