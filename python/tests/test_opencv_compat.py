"""The OpenCV-compatible functions against cv2 itself on real pairs: MoveIt's 50 eye-to-hand
pairs and ViSP's 8 Franka eye-in-hand stations. Within 0.05° and 2 mm of OpenCV's result for the
same method (docs/python.md, "Differences from OpenCV")."""

import cv2
import numpy as np
import pytest

import handeye
from conftest import homogeneous, moveit_samples, rotation_angle_deg, visp_franka

METHODS = ["TSAI", "PARK", "HORAUD", "ANDREFF", "DANIILIDIS"]


def lists(robot, camera):
    """OpenCV's four lists: gripper2base = base_from_flange, target2cam = camera_from_target."""
    return (
        [m[:3, :3] for m in robot],
        [m[:3, 3:] for m in robot],
        [m[:3, :3] for m in camera],
        [m[:3, 3:] for m in camera],
    )


def eye_to_hand(robot, camera):
    """OpenCV's recipe for eye-to-hand: pass base2gripper (the inverses) as gripper2base."""
    return [np.linalg.inv(m) for m in robot], camera


def test_constants_have_opencvs_values():
    for name in METHODS:
        assert getattr(handeye, f"CALIB_HAND_EYE_{name}") == getattr(cv2, f"CALIB_HAND_EYE_{name}")
    for name in ["SHAH", "LI"]:
        assert getattr(handeye, f"CALIB_ROBOT_WORLD_HAND_EYE_{name}") == getattr(cv2, f"CALIB_ROBOT_WORLD_HAND_EYE_{name}")


@pytest.mark.parametrize("data", ["moveit", "visp"])
@pytest.mark.parametrize("name", METHODS)
def test_calibrate_hand_eye_matches_cv2(data, name):
    if data == "moveit":
        robot, camera = eye_to_hand(*moveit_samples())
    else:
        robot, camera = visp_franka()
    args = lists(robot, camera)
    method = getattr(cv2, f"CALIB_HAND_EYE_{name}")
    r_cv, t_cv = cv2.calibrateHandEye(*args, method=method)
    r, t = handeye.calibrate_hand_eye(*args, method=method, units="m")
    assert r.shape == (3, 3) and t.shape == (3, 1)
    angle = rotation_angle_deg(r, r_cv)
    dist_mm = 1000 * np.linalg.norm(t - t_cv)
    print(f"{data} {name}: {angle:.5f}° {dist_mm:.4f} mm from cv2")
    assert angle < 0.05
    assert dist_mm < 2.0


@pytest.mark.parametrize("name", METHODS)
def test_calibrate_hand_eye_matches_cv2_in_millimetres(name):
    """OpenCV's Andreff and Daniilidis (and Li, below) mix unitless and length rows in one linear
    system, so cv2's answer depends on the unit of the translations: the same stations in mm give
    another X than in m (docs/python.md). The library follows `units=`."""
    robot, camera = visp_franka()
    args = lists([homogeneous(m[:3, :3], 1000 * m[:3, 3]) for m in robot], [homogeneous(m[:3, :3], 1000 * m[:3, 3]) for m in camera])
    method = getattr(cv2, f"CALIB_HAND_EYE_{name}")
    r_cv, t_cv = cv2.calibrateHandEye(*args, method=method)
    r, t = handeye.calibrate_hand_eye(*args, method=method, units="mm")
    assert rotation_angle_deg(r, r_cv) < 0.05
    assert np.linalg.norm(t - t_cv) < 2.0


def test_rotation_vectors_and_names_give_the_same_answer():
    robot, camera = eye_to_hand(*moveit_samples())
    r_g, t_g, r_c, t_c = lists(robot, camera)
    r1, t1 = handeye.calibrate_hand_eye(r_g, t_g, r_c, t_c, handeye.CALIB_HAND_EYE_PARK)
    rv_g = [cv2.Rodrigues(r)[0] for r in r_g]
    rv_c = [cv2.Rodrigues(r)[0].ravel() for r in r_c]
    r2, t2 = handeye.calibrate_hand_eye(rv_g, t_g, rv_c, t_c, method="park")
    assert rotation_angle_deg(r1, r2) < 1e-9
    assert np.abs(t1 - t2).max() < 1e-9
    # Keyword arguments by OpenCV's names.
    r3, t3 = handeye.calibrate_hand_eye(
        R_gripper2base=r_g, t_gripper2base=t_g, R_target2cam=r_c, t_target2cam=t_c, method="park"
    )
    assert np.abs(t1 - t3).max() == 0


def test_nonlinear_is_near_the_published_moveit_result():
    robot, camera = eye_to_hand(*moveit_samples())
    r, t = handeye.calibrate_hand_eye(*lists(robot, camera), method="nonlinear", units="m")
    # MoveIt's expectation, rounded to 3 decimals (shared/data/README.md).
    assert np.abs(t.ravel() - [0.659, -0.249, 0.830]).max() < 0.002


def test_opencv_forms_motions_from_every_pair_of_stations():
    """cv2's rotation does not depend on the order of the stations: it uses every pair i < j, as
    handeye does (not consecutive stations). Its translation moves by a few hundredths of a mm
    under a permutation: a motion is written from the earlier station to the later, and swapping
    them inverts it (handeye::motion::opencv)."""
    robot, camera = eye_to_hand(*moveit_samples())
    args = lists(robot, camera)
    perm = np.random.default_rng(7).permutation(len(robot))
    shuffled = [[a[i] for i in perm] for a in args]
    for name in ["TSAI", "PARK", "HORAUD"]:
        m = getattr(cv2, f"CALIB_HAND_EYE_{name}")
        r1, t1 = cv2.calibrateHandEye(*args, method=m)
        r2, t2 = cv2.calibrateHandEye(*shuffled, method=m)
        assert rotation_angle_deg(r1, r2) < 1e-9, name
        assert 1000 * np.linalg.norm(t1 - t2) < 0.2, name
        # handeye follows cv2 on the shuffled stations too.
        h2 = handeye.calibrate_hand_eye(*shuffled, method=m, units="m")
        assert rotation_angle_deg(h2[0], r2) < 1e-6
        assert 1000 * np.linalg.norm(h2[1] - t2) < 1e-3


VISP_PUBLISHED_T = np.array([0.05771519632, -0.03392488515, -0.04227690244])
VISP_PUBLISHED_ROTVEC = np.array([0.001783530191, 0.009173747947, 1.581782359])


@pytest.mark.parametrize("name", METHODS)
def test_the_librarys_variant_is_near_vispss_published_result(name):
    """variant="handeye" (the library's closed forms) on ViSP's stations, against ViSP's published
    flange_from_camera: within 0.08° and 0.5 mm for every method, where OpenCV's Tsai is 0.254°
    and its Andreff 8.0 mm away (shared/data/README.md)."""
    robot, camera = visp_franka()
    r, t = handeye.calibrate_hand_eye(*lists(robot, camera), method=name.lower(), units="m", variant="handeye")
    angle = rotation_angle_deg(r, cv2.Rodrigues(VISP_PUBLISHED_ROTVEC)[0])
    dist_mm = 1000 * np.linalg.norm(t.ravel() - VISP_PUBLISHED_T)
    print(f"visp {name} (handeye): {angle:.4f}° {dist_mm:.3f} mm from the published result")
    assert angle < 0.08
    assert dist_mm < 0.5


@pytest.mark.parametrize("data", ["moveit", "visp"])
@pytest.mark.parametrize("name", ["SHAH", "LI"])
def test_calibrate_robot_world_hand_eye_matches_cv2(data, name):
    """cv2.calibrateRobotWorldHandEye on the same stations: world = the target,
    world2cam = camera_from_target, base2gripper = flange_from_base."""
    if data == "moveit":
        robot, camera = eye_to_hand(*moveit_samples())
    else:
        robot, camera = visp_franka()
    inv = [np.linalg.inv(m) for m in robot]
    args = ([m[:3, :3] for m in camera], [m[:3, 3:] for m in camera], [m[:3, :3] for m in inv], [m[:3, 3:] for m in inv])
    method = getattr(cv2, f"CALIB_ROBOT_WORLD_HAND_EYE_{name}")
    cv = cv2.calibrateRobotWorldHandEye(*args, method=method)
    ours = handeye.calibrate_robot_world_hand_eye(*args, method=method, units="m")
    # The library's variant: X near ViSP's published result where OpenCV's Li is 43 mm away.
    if data == "visp":
        lib = handeye.calibrate_robot_world_hand_eye(*args, method=method, units="m", variant="handeye")
        flange_from_camera = np.linalg.inv(homogeneous(lib[2], lib[3]))
        assert 1000 * np.linalg.norm(flange_from_camera[:3, 3] - VISP_PUBLISHED_T) < 0.5
    for (r, t), (r_cv, t_cv) in zip([ours[:2], ours[2:]], [cv[:2], cv[2:]]):
        assert r.shape == (3, 3) and t.shape == (3, 1)
        angle = rotation_angle_deg(r, r_cv)
        dist_mm = 1000 * np.linalg.norm(t - t_cv)
        print(f"{data} {name}: {angle:.5f}° {dist_mm:.4f} mm from cv2")
        assert angle < 0.05
        assert dist_mm < 2.0
