"""Type stubs of the handeye package (docs/python.md)."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
PathLike = Union[str, "os.PathLike[str]"]

CALIB_HAND_EYE_TSAI: int
"""Tsai & Lenz 1989 (OpenCV's value 0)."""
CALIB_HAND_EYE_PARK: int
"""Park & Martin 1994 (1)."""
CALIB_HAND_EYE_HORAUD: int
"""Horaud & Dornaika 1995 (2)."""
CALIB_HAND_EYE_ANDREFF: int
"""Andreff, Horaud & Espiau 1999 (3)."""
CALIB_HAND_EYE_DANIILIDIS: int
"""Daniilidis 1999, dual quaternions (4)."""
CALIB_ROBOT_WORLD_HAND_EYE_SHAH: int
"""Shah 2013 (OpenCV's value 0)."""
CALIB_ROBOT_WORLD_HAND_EYE_LI: int
"""Li, Wang & Wu 2010 (1)."""

class InputError(ValueError):
    """Bad input: a malformed file, a wrong field, shape or name (the command's exit code 2)."""

class DegenerateError(ValueError):
    """The data were read but cannot determine the result (exit code 1)."""

class InconsistentError(ValueError):
    """The data disagree with the result beyond their stated errors (exit code 1)."""

def calibrate_hand_eye(
    R_gripper2base: Sequence[ArrayLike],
    t_gripper2base: Sequence[ArrayLike],
    R_target2cam: Sequence[ArrayLike],
    t_target2cam: Sequence[ArrayLike],
    method: Union[int, str, None] = None,
    *,
    units: str = "mm",
    variant: str = "opencv",
) -> Tuple[np.ndarray, np.ndarray]:
    """``cv2.calibrateHandEye``: ``(R_cam2gripper (3, 3), t_cam2gripper (3, 1))``.

    Rotations are 3×3 matrices or rotation vectors, translations 3 values, one per station.
    ``method`` is a ``CALIB_HAND_EYE_*`` constant (default Tsai, as OpenCV) or a name
    (``"park"``, …, ``"nonlinear"``). ``units`` (``"mm"`` or ``"m"``) is the unit of the
    translations, used only by the checks' length thresholds; the result is in the same unit.
    ``variant``: ``"opencv"`` (OpenCV 5.1's formulations, the same numbers as ``cv2``) or
    ``"handeye"`` (the library's closed forms; docs/python.md says how they differ).
    Data that cannot determine X raise :class:`DegenerateError` instead of returning a number.
    """

def calibrate_robot_world_hand_eye(
    R_world2cam: Sequence[ArrayLike],
    t_world2cam: Sequence[ArrayLike],
    R_base2gripper: Sequence[ArrayLike],
    t_base2gripper: Sequence[ArrayLike],
    method: Union[int, str, None] = None,
    *,
    units: str = "mm",
    variant: str = "opencv",
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``cv2.calibrateRobotWorldHandEye``: ``(R_base2world, t_base2world, R_gripper2cam, t_gripper2cam)``.

    ``method`` is a ``CALIB_ROBOT_WORLD_HAND_EYE_*`` constant (default Shah) or a name
    (``"shah"``, ``"li"``, ``"nonlinear"``); ``units`` and ``variant`` as for
    :func:`calibrate_hand_eye`.
    """

class Transform:
    """``parent_from_child``: maps coordinates in ``child`` to ``parent``, translation in ``units``."""

    parent: str
    """The frame mapped into."""
    child: str
    """The frame mapped from."""

    def __init__(
        self, matrix: ArrayLike, parent: str, child: str, units: str = "mm", covariance: Optional[ArrayLike] = None
    ) -> None:
        """From a 4×4 homogeneous matrix (checked rigid, made exact) and, optionally, its 6×6
        covariance: left perturbation ``T = exp(δ)·T̂``, ``δ = (ω rad, v units)``, parent frame
        (checked symmetric and positive semi-definite)."""
    @staticmethod
    def read(path: str, parent: Optional[str] = None, child: Optional[str] = None) -> "Transform":
        """The transform of a transform file (``FILE`` or ``FILE#name``; JSON or YAML, any rotation
        format, as the command reads it): the one it holds, or ``parent_from_child`` when both are
        given. A record that names no frames needs ``parent`` and ``child``."""
    @staticmethod
    def read_all(
        path: PathLike, parent: Optional[str] = None, child: Optional[str] = None
    ) -> Dict[str, "Transform"]:
        """Every transform of a transform file, by name (its key, ``name`` field or list index)."""
    def with_covariance_of(self, covariance: Optional[ArrayLike]) -> "Transform":
        """The same transform with a 6×6 covariance (ω rad, v ``units``), or None to drop it."""
    @property
    def covariance(self) -> Optional[np.ndarray]:
        """The 6×6 covariance (ω rad, v ``units``; left perturbation, parent frame), or None."""
    @staticmethod
    def from_rotation(
        rotation: ArrayLike, translation: ArrayLike, parent: str, child: str, format: str = "matrix", units: str = "mm"
    ) -> "Transform":
        """From a rotation in a named format and a translation.

        Formats: ``matrix`` (3×3), ``rotvec`` (rad), ``quaternion_wxyz``, ``quaternion_xyzw``,
        ``euler:SEQ`` (degrees; ``xyz`` extrinsic, ``XYZ`` intrinsic), or a vendor's name
        (``kuka``, ``abb``, ``fanuc``, ``ur``, ``yaskawa``, ``staubli``).
        """
    @staticmethod
    def from_rotvec(rotvec: ArrayLike, translation: ArrayLike, parent: str, child: str, units: str = "mm") -> "Transform":
        """From a rotation vector θ·axis (rad) and a translation."""
    @staticmethod
    def from_quaternion(
        quaternion: ArrayLike, translation: ArrayLike, parent: str, child: str, order: str = "wxyz", units: str = "mm"
    ) -> "Transform":
        """From a unit quaternion (``order`` ``"wxyz"`` or ``"xyzw"``) and a translation."""
    @staticmethod
    def from_euler(
        angles_deg: ArrayLike, sequence: str, translation: ArrayLike, parent: str, child: str, units: str = "mm"
    ) -> "Transform":
        """From Euler angles in degrees of a named sequence and a translation."""
    @staticmethod
    def from_json(text: str) -> "Transform":
        """From the text of :meth:`to_json`."""
    @property
    def name(self) -> str:
        """``parent_from_child``."""
    @property
    def units(self) -> str:
        """The length unit of the translation (``"mm"`` or ``"m"``)."""
    @property
    def matrix(self) -> np.ndarray:
        """The 4×4 homogeneous matrix."""
    @property
    def rotation_matrix(self) -> np.ndarray:
        """The 3×3 rotation matrix."""
    @property
    def translation(self) -> np.ndarray:
        """The translation (3,), ``units``."""
    @property
    def rotvec(self) -> np.ndarray:
        """The rotation vector θ·axis (3,), rad."""
    def rotation(self, format: str) -> np.ndarray:
        """The rotation's values in a named format (see :meth:`from_rotation`)."""
    def quaternion(self, order: str = "wxyz") -> np.ndarray:
        """The unit quaternion, w ≥ 0."""
    def euler(self, sequence: str) -> np.ndarray:
        """Euler angles in degrees of a named sequence."""
    def inverse(self) -> "Transform":
        """``child_from_parent``, with the covariance carried (``Ad_{T⁻¹}·Σ·Ad_{T⁻¹}ᵀ``)."""
    def to_units(self, units: str) -> "Transform":
        """The same transform with its translation in another unit."""
    def apply(self, points: ArrayLike) -> np.ndarray:
        """Points (N×3, ``units``) of ``child`` expressed in ``parent``."""
    def __matmul__(self, other: "Transform") -> "Transform":
        """``a_from_b @ b_from_c`` is ``a_from_c``; frames that do not chain, or different units,
        raise :class:`InputError`. Covariances are carried to first order with the two factors
        independent (a factor without one counts as exact)."""
    def __eq__(self, other: object) -> bool:
        """Same frames, unit, matrix and covariance."""
    def to_json(self) -> str:
        """The library's transform document (matrix, rotvec, translation, quaternion_wxyz, covariance)."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""

class HandEyeResult:
    """The AX=XB / AX=YB workflow's result: the document of ``handeye axxb --json``."""

    @property
    def x(self) -> Optional[Transform]:
        """X: ``flange_from_camera`` (eye-in-hand) or ``base_from_camera`` (eye-to-hand)."""
    @property
    def y(self) -> Optional[Transform]:
        """Y: ``base_from_target`` (eye-in-hand) or ``flange_from_target`` (eye-to-hand)."""
    @property
    def covariance(self) -> Optional[np.ndarray]:
        """X's 6×6 covariance (left perturbation, (ω rad, v units), parent frame), or None."""
    @property
    def method(self) -> str:
        """The method of the result."""
    @property
    def consistent(self) -> bool:
        """The result passed the χ² consistency test."""
    @property
    def residuals(self) -> Dict[str, Tuple[float, float]]:
        """Each pair's residual against Y, by pair id: (rotation deg, translation units)."""
    @property
    def checks(self) -> Dict[str, Any]:
        """The checks on all pairs (the document's ``checks``)."""
    @property
    def rejected(self) -> Dict[str, Tuple[float, float]]:
        """The pairs rejected as outliers, by id: (rotation deg, translation units)."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text: compact, or (``pretty``) byte for byte ``handeye axxb --json``."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "HandEyeResult":
        """From the text of :meth:`to_json` (or of ``handeye axxb --json``)."""

class RunResult:
    """A project's results: the document ``handeye run`` writes as results.json."""

    @property
    def flange_from_camera(self) -> Transform:
        """The static method's hand-eye transform."""
    def to_json(self, *, pretty: bool = False) -> str:
        """results.json's document as JSON text: compact, or (``pretty``) byte for byte the
        results.json ``handeye run`` writes."""
    def report(self, out: PathLike, *, images: Optional[PathLike] = None) -> None:
        """Write the report (one self-contained HTML page, the same bytes as ``handeye run
        --report``) to ``out``, never over one of the project's files; thumbnails from ``images``
        (default: the project's folder when the result came from :func:`run`, else none)."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "RunResult":
        """From the text of results.json."""

class CameraCalibration:
    """A camera calibration: the document of ``handeye intrinsics --json``."""

    @property
    def camera_matrix(self) -> np.ndarray:
        """The 3×3 camera matrix, px."""
    @property
    def dist_coeffs(self) -> np.ndarray:
        """The distortion coefficients in OpenCV's order."""
    @property
    def rms_px(self) -> float:
        """The RMS reprojection error, px."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text: compact, or (``pretty``) as ``handeye intrinsics --json``."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "CameraCalibration":
        """From the text of :meth:`to_json`."""

class Detection:
    """One image's detection: an entry of ``handeye detect --json``."""

    @property
    def corners(self) -> np.ndarray:
        """The corners, px, N×2, in the order of :attr:`ids`."""
    @property
    def ids(self) -> np.ndarray:
        """Each corner's id, ``row · cols + col`` of the board's inner corners."""
    @property
    def found(self) -> bool:
        """The board was found."""
    @property
    def reason(self) -> Optional[str]:
        """Why the board was not found."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text (compact, or ``pretty`` in the command's layout)."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str, board: Optional[str] = None) -> "Detection":
        """From the text of :meth:`to_json`; ``board`` (its spec) is needed only for a partial
        board, to number its corners."""
    def __eq__(self, other: object) -> bool:
        """Same document and ids."""

class Fit:
    """A shape fitted to probe points: the document of ``handeye fit SHAPE --json``."""

    @property
    def shape(self) -> str:
        """``plane``, ``line``, ``sphere``, ``circle``, ``cylinder`` or ``cone``."""
    @property
    def parameters(self) -> Dict[str, Any]:
        """The shape's parameters by name (lengths in ``units``; docs/commands.md lists them)."""
    @property
    def units(self) -> str:
        """The length unit of the results."""
    @property
    def rms(self) -> float:
        """The RMS orthogonal distance of the points used, ``units``."""
    @property
    def residuals(self) -> np.ndarray:
        """Every point's signed residual (positive outside), ``units``, in the points' order."""
    @property
    def rejected(self) -> List[int]:
        """The indices of the points rejected as outliers (``robust=True``)."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text: compact, or (``pretty``) byte for byte the command's."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "Fit":
        """From the text of :meth:`to_json` (or of the command's ``--json``)."""

class BlockFrame:
    """The world frame from three faces of a block: the document of ``handeye frame block --json``."""

    @property
    def frame(self) -> Transform:
        """``tracker_from_world``, with its covariance when σ is given or estimated."""
    @property
    def rms(self) -> float:
        """The RMS residual of all faces' points, ``units``."""
    @property
    def max_residual(self) -> float:
        """The largest residual, ``units``."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text: compact, or (``pretty``) byte for byte the command's."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "BlockFrame":
        """From the text of :meth:`to_json`."""

class FlangeFrame:
    """The flange frame from its face, cylinder and x-reference: ``handeye frame flange --json``."""

    @property
    def frame(self) -> Transform:
        """``tracker_from_flange``, with its covariance when σ is given or estimated."""
    @property
    def rms(self) -> float:
        """The RMS residual of all fits, ``units``."""
    @property
    def max_residual(self) -> float:
        """The largest residual, ``units``."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text: compact, or (``pretty``) byte for byte the command's."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "FlangeFrame":
        """From the text of :meth:`to_json`."""

class Registration:
    """Known points registered to measured ones: the document of ``handeye register --json``."""

    @property
    def frame(self) -> Transform:
        """``parent_from_child``, with its covariance when σ is given or estimated."""
    @property
    def rms(self) -> float:
        """The RMS distance of the registered points, ``units``."""
    @property
    def max_residual(self) -> float:
        """The largest distance, ``units``."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text: compact, or (``pretty``) byte for byte the command's."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "Registration":
        """From the text of :meth:`to_json`."""

class StaticChain:
    """The static method's result (paper eq. 2–4): the document of ``handeye static --json``."""

    @property
    def flange_from_camera(self) -> Transform:
        """Paper eq. 4, with its covariance when the inputs had any."""
    @property
    def tracker_from_board(self) -> Transform:
        """The board in the tracker (given, or eq. 2)."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text (compact, or ``pretty`` in the command's layout)."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "StaticChain":
        """From the text of :meth:`to_json`."""

class Average:
    """The mean of several estimates (paper eq. 12–14): the document of ``handeye average --json``."""

    @property
    def mean(self) -> Transform:
        """The mean transform."""
    @property
    def deviations(self) -> Dict[str, Tuple[float, float]]:
        """Each estimate's deviation from the mean, by id: (rotation deg, translation units)."""
    def to_json(self, *, pretty: bool = False) -> str:
        """The document as JSON text: compact, or (``pretty``) byte for byte the command's."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""
    @staticmethod
    def from_json(text: str) -> "Average":
        """From the text of :meth:`to_json`."""

def solve_axxb(
    pairs: Union[PathLike, Sequence[ArrayLike]],
    camera_from_target: Optional[Sequence[ArrayLike]] = None,
    *,
    ids: Optional[List[str]] = None,
    setup: Optional[str] = None,
    method: str = "nonlinear",
    units: str = "mm",
    format: str = "pairs",
    reject_outliers: bool = True,
    accept_inconsistent: bool = False,
    cross_validate: Optional[int] = None,
) -> HandEyeResult:
    """AX=XB: the library's workflow (checks, outlier rejection, the method, the consistency test).

    ``pairs`` is a pose-pairs file (``format`` ``pairs``, ``moveit``, ``camodocal``, ``visp``
    or ``aubo``; ``setup`` where the file does not say it), or the ``base_from_flange`` 4×4
    matrices with ``camera_from_target`` beside them, ``setup`` (``"eye_in_hand"`` or
    ``"eye_to_hand"``) and ``units`` given, and optional ``ids`` (default the list index).
    ``method``: ``nonlinear`` (default, with a covariance), ``tsai``, ``park``, ``horaud``,
    ``andreff``, ``daniilidis`` or ``all``. ``cross_validate=K``: K seeded halvings of the
    stations, each half through the default workflow, to check the covariance of X (as
    ``--cross-validate=K``; at least 8 stations); the result's ``to_dict()["cross_validation"]``.
    """

def solve_axyb(
    pairs: Union[PathLike, Sequence[ArrayLike]],
    camera_from_target: Optional[Sequence[ArrayLike]] = None,
    *,
    ids: Optional[List[str]] = None,
    setup: Optional[str] = None,
    method: str = "nonlinear",
    units: str = "mm",
    format: str = "pairs",
    reject_outliers: bool = True,
    accept_inconsistent: bool = False,
    cross_validate: Optional[int] = None,
) -> HandEyeResult:
    """AX=YB: as :func:`solve_axxb` with the methods ``nonlinear``, ``shah``, ``li`` or ``all``."""

def run(project: PathLike, *, skip_bad: bool = False, accept_inconsistent: bool = False) -> RunResult:
    """Run a calibration project (TOML) from its raw files, as ``handeye run`` (nothing is written)."""

def report(results: Union[RunResult, PathLike], out: PathLike, *, images: Optional[PathLike] = None) -> None:
    """Write the report of a :class:`RunResult` or of a results.json file to ``out`` (as
    ``handeye report``; never over results.json or the project's files), thumbnails from ``images``."""

def static_chain(
    tracker_from_flange: Transform,
    camera_from_board: Transform,
    *,
    tracker_from_board: Optional[Transform] = None,
    tracker_from_world: Optional[Transform] = None,
    world_from_board: Optional[Transform] = None,
    units: Optional[str] = None,
) -> StaticChain:
    """The static method (paper eq. 2–4), as ``handeye static``: ``flange_from_camera``.

    The board is given as ``tracker_from_board``, or as ``tracker_from_world`` and
    ``world_from_board``; each argument must be the transform of the frames it names. When any
    input has a covariance the results carry theirs, propagated to first order with the inputs
    independent (an input without one counts as exact). ``units``: of the result (default the
    inputs' common unit, else mm with a warning).
    """

def average(
    transforms: Sequence[Transform], *, method: str = "chordal", ids: Optional[List[str]] = None, units: Optional[str] = None
) -> Average:
    """The mean of estimates of one transform (all of the same frames), as ``handeye average``.

    ``method``: ``chordal`` (default), ``rodrigues`` (paper eq. 13) or ``geodesic``; ``ids``
    name the estimates in the result (default the list index; each once).
    """

Points = Union[PathLike, ArrayLike]
"""A point file (``FILE`` or ``FILE#label``: CSV, whitespace text or NIST .ds) or an N×3 array."""

def fit(
    shape: str,
    points: Points,
    *,
    ids: Optional[List[str]] = None,
    sigma: Optional[float] = None,
    robust: bool = False,
    threshold: float = 3.0,
    min_arc_deg: float = 30.0,
    tip_radius: float = 0.0,
    outward: Optional[ArrayLike] = None,
    input_units: str = "mm",
    units: Optional[str] = None,
) -> Fit:
    """A shape (``plane``, ``line``, ``sphere``, ``circle``, ``cylinder``, ``cone``) fitted to
    probe points by orthogonal distances, as ``handeye fit``.

    An array is in ``input_units`` (as is a file that states no unit), with optional ``ids``.
    ``sigma`` (mm): the probe's per-coordinate σ for the covariance (default: estimated);
    ``robust``: reject outliers beyond ``threshold``·σ; ``min_arc_deg``: shortest arc of a circle
    or cylinder; ``tip_radius`` (mm): the points are centres of a ball tip (negative for a bore);
    ``outward``: a plane's direction out of the material (needed with ``tip_radius``);
    ``units``: of the results (default the points').
    """

def fit_plane(points: Points, **options: Any) -> Fit:
    """``fit("plane", points, **options)``: ``point`` (the centroid), ``normal``."""

def fit_line(points: Points, **options: Any) -> Fit:
    """``fit("line", points, **options)``: ``point`` (the centroid), ``direction``."""

def fit_sphere(points: Points, **options: Any) -> Fit:
    """``fit("sphere", points, **options)``: ``center``, ``radius``."""

def fit_circle(points: Points, **options: Any) -> Fit:
    """``fit("circle", points, **options)``: ``center``, ``normal``, ``radius`` (in 3-D)."""

def fit_cylinder(points: Points, **options: Any) -> Fit:
    """``fit("cylinder", points, **options)``: ``axis_point``, ``axis_direction``, ``radius``."""

def fit_cone(points: Points, **options: Any) -> Fit:
    """``fit("cone", points, **options)``: ``axis_point``, ``axis_direction``, ``apex_angle_deg``, ``apex``, …"""

def block_frame(
    primary: Points,
    secondary: Points,
    tertiary: Points,
    *,
    sigma: Optional[float] = None,
    robust: bool = False,
    threshold: float = 3.0,
    tip_radius: float = 0.0,
    min_face_angle_deg: float = 10.0,
    input_units: str = "mm",
    units: Optional[str] = None,
) -> BlockFrame:
    """The world frame from three faces of a block (CMM 3-2-1), as ``handeye frame block``:
    z the primary face's outward normal, x the secondary's made orthogonal, origin the three
    planes' intersection. Options as for :func:`fit`; faces nearer than ``min_face_angle_deg``
    to parallel are refused."""

def flange_frame(
    face: Points,
    cylinder: Points,
    x_ref: Points,
    *,
    sigma: Optional[float] = None,
    robust: bool = False,
    threshold: float = 3.0,
    min_arc_deg: float = 30.0,
    tip_radius: float = 0.0,
    min_xref_fraction: float = 0.1,
    input_units: str = "mm",
    units: Optional[str] = None,
) -> FlangeFrame:
    """The flange frame from its end face, cylinder and an x-reference (one point, or ≥ 3 around
    the pin hole), as ``handeye frame flange``. Options as for :func:`fit`."""

def board_frame(
    board: str,
    points: Points,
    *,
    ids: Optional[List[str]] = None,
    sigma: Optional[float] = None,
    match_tolerance: float = 0.5,
    input_units: str = "mm",
    units: Optional[str] = None,
) -> Registration:
    """The board frame from probed points of the board: ``tracker_from_board``, as ``handeye frame
    board``. ``board`` is a chessboard spec (``chessboard:COLSxROWS:SQUARE``, inner corners with
    ids ``i_j``) or a file of the board's known points; the probed points are matched by id, else
    by their distances (``match_tolerance`` mm)."""

def register(
    reference: Points,
    measured: Points,
    *,
    reference_ids: Optional[List[str]] = None,
    measured_ids: Optional[List[str]] = None,
    parent: str = "tracker",
    child: str = "body",
    sigma: Optional[float] = None,
    match_tolerance: float = 0.5,
    input_units: str = "mm",
    units: Optional[str] = None,
) -> Registration:
    """A body's known points (its frame) registered to the same points measured: ``parent_from_child``,
    as ``handeye register``. Points are matched by id when both sets have ids, else by their
    distances (``match_tolerance`` mm)."""

def detect(image: Union[PathLike, np.ndarray], board: str, *, allow_partial: bool = False) -> Detection:
    """Find the board (``chessboard:COLSxROWS[:SQUARE]``) in an image file or a grey uint8 array."""

def calibrate_camera(
    images: Sequence[PathLike],
    board: str,
    *,
    rational: bool = False,
    fix: Optional[str] = None,
    board_warp: bool = False,
) -> CameraCalibration:
    """Calibrate a camera from images of a board (``chessboard:COLSxROWS:SQUARE``), as ``handeye intrinsics``.

    ``board_warp=True`` estimates the board's deflection with the intrinsics (``--board-warp``):
    ``to_dict()["board_warp"]`` holds ``deflection_mm`` (the board's middle relative to its edges
    along x and y, along the board's +z), ``std_dev_mm`` and ``extent_mm``.
    """
