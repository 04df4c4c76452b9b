"""The measurement module (fits, frames, registration), the static chain and averaging: against
the `handeye` command on the same files (its `--json` text byte for byte), against exact
synthetic truth, and the static chain's covariance against a Monte Carlo in NumPy."""

import subprocess

import cv2
import numpy as np
import pytest

import handeye
from conftest import ROOT, cli

EX = "examples"


def cli_text(*args):
    """The command's stdout (run at the repository's root, so that file names match)."""
    p = subprocess.run([cli(), *args], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    return p.stdout


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.mark.parametrize(
    "shape, points",
    [
        ("plane", f"{EX}/measure/block.csv#primary"),
        ("sphere", f"{EX}/measure/ball.txt"),
        ("circle", f"{EX}/measure/flange.csv#cylinder"),
        ("cylinder", f"{EX}/measure/flange.csv#cylinder"),
    ],
)
def test_fit_equals_the_command(shape, points):
    r = handeye.fit(shape, points)
    assert r.to_json(pretty=True) == cli_text("fit", shape, points, "--json")
    assert r.shape == shape and r.units == "mm" and len(r.residuals) == r.to_dict()["points"]
    by_name = getattr(handeye, f"fit_{shape}")(points, sigma=0.05, robust=True)
    assert by_name.to_json(pretty=True) == cli_text("fit", shape, points, "--sigma", "0.05", "--robust", "--json")


def orthonormal(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_fits_recover_exact_synthetic_shapes():
    r = orthonormal(1)
    axis, centre = r[:, 2], np.array([10.0, -20.0, 30.0])
    angles = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    heights = np.tile([-15.0, 0.0, 25.0], 4)
    ring = np.cos(angles)[:, None] * r[:, 0] + np.sin(angles)[:, None] * r[:, 1]
    line = handeye.fit_line(centre + np.outer(np.arange(-5.0, 6.0), axis))
    assert np.abs(np.abs(np.dot(line.parameters["direction"], axis)) - 1) < 1e-12
    cylinder = handeye.fit_cylinder(centre + 40.0 * ring + heights[:, None] * axis)
    assert abs(cylinder.parameters["radius"] - 40.0) < 1e-9
    assert abs(abs(np.dot(cylinder.parameters["axis_direction"], axis)) - 1) < 1e-12
    # A cone of half-angle 20° with its apex at `centre`, opening along `axis`.
    z = np.tile([10.0, 20.0, 35.0], 4)
    cone = handeye.fit_cone(centre + (z * np.tan(np.radians(20)))[:, None] * ring + z[:, None] * axis)
    assert abs(cone.parameters["apex_angle_deg"] - 40.0) < 1e-7
    assert np.abs(np.array(cone.parameters["apex"]) - centre).max() < 1e-7
    assert cone.rms < 1e-9 and "Fit(cone" in repr(cone)


def test_line_and_cone_equal_the_command(tmp_path):
    rng = np.random.default_rng(5)
    r = orthonormal(2)
    t = np.linspace(-40, 40, 15)
    line = np.array([5.0, 6.0, 7.0]) + np.outer(t, r[:, 0]) + rng.normal(scale=0.05, size=(15, 3))
    a = np.linspace(0, 2 * np.pi, 20, endpoint=False)
    z = np.tile([10.0, 20.0, 30.0, 40.0], 5)
    ring = np.cos(a)[:, None] * r[:, 0] + np.sin(a)[:, None] * r[:, 1]
    cone = (z * np.tan(np.radians(25)))[:, None] * ring + z[:, None] * r[:, 2] + rng.normal(scale=0.05, size=(20, 3))
    for shape, pts in [("line", line), ("cone", cone)]:
        f = tmp_path / f"{shape}.csv"
        np.savetxt(f, pts, delimiter=",", header="x,y,z", comments="", fmt="%.6f")
        assert handeye.fit(shape, str(f)).to_json(pretty=True) == cli_text("fit", shape, str(f), "--json")


def test_points_as_an_array_equal_the_file_route(tmp_path):
    f = tmp_path / "ball.txt"
    pts = np.loadtxt(ROOT / EX / "measure/ball.txt")
    np.savetxt(f, pts * 1e-3, header="units: m")
    from_file = handeye.fit_sphere(str(f)).to_dict()
    from_array = handeye.fit_sphere(pts * 1e-3, input_units="m").to_dict()
    assert from_file.pop("file") == str(f) and from_array.pop("file") == "points"
    assert from_file == from_array and from_array["units"] == "m"
    with pytest.raises(handeye.InputError, match="shape"):
        handeye.fit_sphere(pts[:, :2])
    with pytest.raises(handeye.DegenerateError):
        handeye.fit_sphere(pts[:3])


def test_frames_equal_the_command():
    faces = [f"{EX}/measure/block.csv#{k}" for k in ("primary", "secondary", "tertiary")]
    block = handeye.block_frame(*faces, sigma=0.05)
    args = ["--primary", faces[0], "--secondary", faces[1], "--tertiary", faces[2], "--sigma", "0.05", "--json"]
    assert block.to_json(pretty=True) == cli_text("frame", "block", *args)
    assert block.frame.name == "tracker_from_world" and block.frame.covariance.shape == (6, 6)
    f = f"{EX}/measure/flange.csv"
    flange = handeye.flange_frame(f"{f}#face", f"{f}#cylinder", f"{f}#pin", sigma=0.05)
    args = ["--face", f"{f}#face", "--cylinder", f"{f}#cylinder", "--x-ref", f"{f}#pin", "--sigma", "0.05", "--json"]
    assert flange.to_json(pretty=True) == cli_text("frame", "flange", *args)
    ref, measured = f"{EX}/measure/markers_flange.csv", f"{EX}/measure/markers_measured.txt"
    reg = handeye.register(ref, measured, child="flange")
    cmd = cli_text("register", "--reference", ref, "--measured", measured, "--child", "flange", "--json")
    assert reg.to_json(pretty=True) == cmd
    assert reg.frame.name == "tracker_from_flange"
    for r in (block, flange, reg):
        assert type(r).__name__ + "(tracker_from_" in repr(r)


def test_register_with_ids_recovers_an_exact_transform():
    truth = handeye.Transform.from_rotvec([0.4, -0.2, 1.1], [100.0, -50.0, 2000.0], "tracker", "body")
    ref = np.random.default_rng(3).uniform(-50, 50, size=(6, 3))
    ids = [f"p{k}" for k in range(6)]
    order = [3, 0, 5, 1, 4, 2]
    measured = truth.apply(ref)[order]
    r = handeye.register(ref, measured, reference_ids=ids, measured_ids=[ids[k] for k in order])
    assert r.to_dict()["matching"] == "id"
    assert np.abs(r.frame.matrix - truth.matrix).max() < 1e-9


def test_board_frame_equals_the_command_and_recovers_exact_truth():
    board, probed = f"{EX}/measure/board.yaml", f"{EX}/measure/board_probed.csv"
    r = handeye.board_frame(board, probed)
    assert r.to_json(pretty=True) == cli_text("frame", "board", "--board", board, "--points", probed, "--json")
    assert r.frame.name == "tracker_from_board"
    # A chessboard spec's inner corners (ids i_j, 30 mm apart) moved by a known transform.
    truth = handeye.Transform.from_rotvec([0.3, 0.5, -0.9], [400.0, 120.0, -800.0], "tracker", "board")
    corners = np.array([[30.0 * i, 30.0 * j, 0.0] for j in range(6) for i in range(9)])
    ids = [f"{i}_{j}" for j in range(6) for i in range(9)]
    pick = [0, 8, 45, 53, 20]
    exact = handeye.board_frame("chessboard:9x6:30mm", truth.apply(corners)[pick], ids=[ids[k] for k in pick])
    assert exact.to_dict()["matching"] == "id"
    assert np.abs(exact.frame.matrix - truth.matrix).max() < 1e-9
    with pytest.raises(handeye.InputError, match="board"):
        handeye.board_frame("chessboard:9x6", truth.apply(corners)[pick], ids=[ids[k] for k in pick])


def paper(name, parent=None, child=None):
    return handeye.Transform.read(f"{EX}/paper/{name}", parent, child)


def test_static_chain_equals_the_command():
    inputs = {
        "tracker_from_flange": paper("tracker_from_flange.json"),
        "tracker_from_world": paper("tracker_from_world.json"),
        "world_from_board": paper("world_from_board.yaml"),
        "camera_from_board": paper("camera_from_board.json"),
    }
    r = handeye.static_chain(**inputs)
    args = [f"--{k.replace('_', '-')}" for k in inputs]
    files = ["tracker_from_flange.json", "tracker_from_world.json", "world_from_board.yaml", "camera_from_board.json"]
    doc = cli_text("static", *[x for a, f in zip(args, files) for x in (a, f"{EX}/paper/{f}")], "--json")
    import json

    doc = json.loads(doc)
    mine = r.to_dict()
    for key in ["flange_from_camera", "tracker_from_board"]:
        assert mine[key] == doc[key], key
    assert [i["name"] for i in mine["inputs"]] == [i["name"] for i in doc["inputs"]]
    assert r.flange_from_camera.covariance is None and "StaticChain(flange_from_camera" in repr(r)
    with pytest.raises(handeye.InputError, match="tracker_from_flange is flange_from_tracker"):
        handeye.static_chain(inputs["tracker_from_flange"].inverse(), inputs["camera_from_board"],
                             tracker_from_board=inputs["tracker_from_world"] @ inputs["world_from_board"])
    with pytest.raises(handeye.InputError, match="given once"):
        handeye.static_chain(inputs["tracker_from_flange"], inputs["camera_from_board"])


def se3_exp(d):
    """exp of (ω, v) as a 4×4 matrix."""
    w, v = d[:3], d[3:]
    th = np.linalg.norm(w)
    k = cv2.Rodrigues(w)[0]
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    if th < 1e-12:
        V = np.eye(3)
    else:
        V = np.eye(3) + (1 - np.cos(th)) / th**2 * W + (th - np.sin(th)) / th**3 * W @ W
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = k, V @ v
    return m


def se3_log(m):
    """log of a 4×4 rigid matrix as (ω, v)."""
    w = cv2.Rodrigues(m[:3, :3])[0].ravel()
    th = np.linalg.norm(w)
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    V = np.eye(3) + (1 - np.cos(th)) / th**2 * W + (th - np.sin(th)) / th**3 * W @ W if th > 1e-12 else np.eye(3)
    return np.concatenate([w, np.linalg.solve(V, m[:3, 3])])


def test_static_chain_covariance_matches_a_monte_carlo():
    rng = np.random.default_rng(7)
    a = rng.normal(size=(6, 6))
    s = np.diag(np.r_[[1e-4] * 3, [0.05] * 3])
    c_flange = s @ (a @ a.T / 6) @ s
    c_camera = np.diag(np.r_[[3e-4] * 3, [0.2] * 3] ** 2)
    tf = paper("tracker_from_flange.json").with_covariance_of(c_flange)
    cb = paper("camera_from_board.json").with_covariance_of(c_camera)
    tb = paper("tracker_from_world.json") @ paper("world_from_board.yaml")
    r = handeye.static_chain(tf, cb, tracker_from_board=tb)
    c = r.flange_from_camera.covariance
    # The same through the Transform's own products and inverses.
    assert np.abs((tf.inverse() @ tb @ cb.inverse()).covariance - c).max() < 1e-12 * np.abs(c).max()
    # Monte Carlo: perturb the inputs on the left, as the convention says, and measure the result's
    # left error.
    n = 20000
    x = r.flange_from_camera.matrix
    lf, lc = np.linalg.cholesky(c_flange), np.linalg.cholesky(c_camera)
    errors = np.empty((n, 6))
    for k in range(n):
        f = se3_exp(lf @ rng.normal(size=6)) @ tf.matrix
        b = se3_exp(lc @ rng.normal(size=6)) @ cb.matrix
        y = np.linalg.inv(f) @ tb.matrix @ np.linalg.inv(b)
        errors[k] = se3_log(y @ np.linalg.inv(x))
    mc = np.cov(errors.T)
    sd = np.sqrt(np.diag(c))
    # Sampling error of a correlation-scaled entry with 20 000 samples is ~1 %; allow 4 %.
    assert np.abs((mc - c) / np.outer(sd, sd)).max() < 0.04
    assert np.abs(np.sqrt(np.diag(mc)) / sd - 1).max() < 0.03
    assert "with covariance" in repr(r)


def test_average_equals_the_command():
    f = f"{EX}/paper/estimates.json"
    estimates = handeye.Transform.read_all(f)
    for method in ["rodrigues", "chordal", "geodesic"]:
        r = handeye.average(list(estimates.values()), method=method, ids=[f"{f}#{k}" for k in estimates])
        assert r.to_json(pretty=True) == cli_text("average", f, "--method", method, "--json")
    assert set(r.deviations) == {f"{f}#{k}" for k in estimates}
    assert r.mean.name == "flange_from_camera" and "Average(geodesic mean of 3" in repr(r)
    with pytest.raises(handeye.InputError, match="not estimates of the same transform"):
        handeye.average([r.mean, r.mean.inverse()])
    with pytest.raises(handeye.InputError, match="given twice"):
        handeye.average([r.mean, r.mean], ids=["a", "a"])
