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

    def __init__(self, matrix: ArrayLike, parent: str, child: str, units: str = "mm") -> None:
        """From a 4×4 homogeneous matrix (checked rigid, made exact)."""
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
        """``child_from_parent``."""
    def to_units(self, units: str) -> "Transform":
        """The same transform with its translation in another unit."""
    def apply(self, points: ArrayLike) -> np.ndarray:
        """Points (N×3, ``units``) of ``child`` expressed in ``parent``."""
    def __matmul__(self, other: "Transform") -> "Transform":
        """``a_from_b @ b_from_c`` is ``a_from_c``; frames that do not chain raise :class:`InputError`."""
    def to_json(self) -> str:
        """The library's transform document (matrix, rotvec, translation, quaternion_wxyz)."""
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
    def to_json(self) -> str:
        """The document as JSON text (``handeye axxb --json``)."""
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
    def to_json(self) -> str:
        """results.json's document as JSON text."""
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
    def to_json(self) -> str:
        """The document as JSON text."""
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
    def to_json(self) -> str:
        """The document as JSON text."""
    def to_dict(self) -> Dict[str, Any]:
        """:meth:`to_json` as a dict."""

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
) -> HandEyeResult:
    """AX=XB: the library's workflow (checks, outlier rejection, the method, the consistency test).

    ``pairs`` is a pose-pairs file (``format`` ``pairs``, ``moveit``, ``camodocal``, ``visp``
    or ``aubo``; ``setup`` where the file does not say it), or the ``base_from_flange`` 4×4
    matrices with ``camera_from_target`` beside them, ``setup`` (``"eye_in_hand"`` or
    ``"eye_to_hand"``) and ``units`` given, and optional ``ids`` (default the list index).
    ``method``: ``nonlinear`` (default, with a covariance), ``tsai``, ``park``, ``horaud``,
    ``andreff``, ``daniilidis`` or ``all``.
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
) -> HandEyeResult:
    """AX=YB: as :func:`solve_axxb` with the methods ``nonlinear``, ``shah``, ``li`` or ``all``."""

def run(project: PathLike, *, skip_bad: bool = False, accept_inconsistent: bool = False) -> RunResult:
    """Run a calibration project (TOML) from its raw files, as ``handeye run`` (nothing is written)."""

def detect(image: Union[PathLike, np.ndarray], board: str, *, allow_partial: bool = False) -> Detection:
    """Find the board (``chessboard:COLSxROWS[:SQUARE]``) in an image file or a grey uint8 array."""

def calibrate_camera(
    images: Sequence[PathLike], board: str, *, rational: bool = False, fix: Optional[str] = None
) -> CameraCalibration:
    """Calibrate a camera from images of a board (``chessboard:COLSxROWS:SQUARE``), as ``handeye intrinsics``."""
