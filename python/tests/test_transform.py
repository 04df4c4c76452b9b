"""handeye.Transform: frames in its name, every rotation format against cv2 / exact values, and
composition that checks the frames."""

import json

import cv2
import numpy as np
import pytest

import handeye


def example():
    rotvec = np.array([0.3, -1.2, 2.0])
    return handeye.Transform.from_rotvec(rotvec, [10.0, -20.0, 30.0], "flange", "camera"), rotvec


def test_rotvec_and_matrix_agree_with_cv2_rodrigues():
    t, rotvec = example()
    assert t.name == "flange_from_camera"
    assert np.abs(t.rotation_matrix - cv2.Rodrigues(rotvec)[0]).max() < 1e-12
    assert np.abs(t.rotvec - rotvec).max() < 1e-12
    assert t.matrix.shape == (4, 4) and np.allclose(t.matrix[:3, 3], [10, -20, 30])
    assert np.allclose(handeye.Transform(t.matrix, "flange", "camera").matrix, t.matrix, atol=1e-12)


def test_quaternion_and_euler_round_trip():
    t, _ = example()
    q = t.quaternion("wxyz")
    assert q[0] >= 0 and abs(np.linalg.norm(q) - 1) < 1e-12
    assert np.allclose(t.quaternion("xyzw"), np.roll(q, -1))
    back = handeye.Transform.from_quaternion(q, t.translation, "flange", "camera")
    assert np.abs(back.matrix - t.matrix).max() < 1e-12
    # Extrinsic xyz: R = Rz(c)·Ry(b)·Rx(a), checked against matrices built here.
    a, b, c = np.radians(t.euler("xyz"))
    rx = cv2.Rodrigues(np.array([a, 0, 0]))[0]
    ry = cv2.Rodrigues(np.array([0, b, 0]))[0]
    rz = cv2.Rodrigues(np.array([0, 0, c]))[0]
    assert np.abs(rz @ ry @ rx - t.rotation_matrix).max() < 1e-12
    e = handeye.Transform.from_euler(t.euler("ZYX"), "ZYX", t.translation, "flange", "camera")
    assert np.abs(e.matrix - t.matrix).max() < 1e-12
    kuka = handeye.Transform.from_rotation(t.rotation("kuka"), t.translation, "flange", "camera", format="kuka")
    assert np.abs(kuka.matrix - t.matrix).max() < 1e-12


def test_composition_checks_frames_and_units():
    x, _ = example()
    c = handeye.Transform.from_rotvec([0, 0, 0.5], [0, 0, 500.0], "camera", "board")
    fb = x @ c
    assert fb.name == "flange_from_board"
    assert np.abs(fb.matrix - x.matrix @ c.matrix).max() < 1e-9
    with pytest.raises(handeye.InputError, match="do not chain"):
        c @ x
    with pytest.raises(handeye.InputError, match="to_units"):
        x @ c.to_units("m")
    assert np.allclose(c.to_units("m").translation, [0, 0, 0.5])
    i = x.inverse()
    assert i.name == "camera_from_flange"
    assert np.abs((x @ i).matrix - np.eye(4)).max() < 1e-12
    p = x.apply([[1.0, 2.0, 3.0]])
    assert np.allclose(p[0], x.rotation_matrix @ [1, 2, 3] + x.translation)


def test_json_is_the_librarys_transform_document():
    x, rotvec = example()
    d = x.to_dict()
    assert d["parent"] == "flange" and d["child"] == "camera" and d["units"] == "mm"
    assert np.allclose(d["rotvec"], rotvec) and np.allclose(d["matrix"], x.matrix)
    back = handeye.Transform.from_json(x.to_json())
    assert back.name == x.name and np.abs(back.matrix - x.matrix).max() < 1e-12
    assert json.loads(back.to_json()) == d
    assert "flange_from_camera" in repr(x) and "mm" in repr(x)


def test_non_rigid_matrix_is_an_input_error():
    m = np.eye(4)
    m[0, 0] = 1.2
    with pytest.raises(handeye.InputError, match="matrix"):
        handeye.Transform(m, "a", "b")
    with pytest.raises(handeye.InputError):
        handeye.Transform.from_rotation([1, 2, 3], [0, 0, 0], "a", "b", format="nonsense")
