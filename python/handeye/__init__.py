"""handeye: hand-eye calibration (docs/python.md).

Two APIs over the same Rust library:

* OpenCV-compatible functions, same arguments, forms and constants as ``cv2``:
  :func:`calibrate_hand_eye`, :func:`calibrate_robot_world_hand_eye`, ``CALIB_HAND_EYE_*``,
  ``CALIB_ROBOT_WORLD_HAND_EYE_*``.
* The library as objects: :class:`Transform` (frames in its name, an optional covariance),
  :func:`solve_axxb`, :func:`solve_axyb`, :func:`static_chain`, :func:`average`, the fits
  (:func:`fit`, :func:`fit_plane` … :func:`fit_cone`) and frames (:func:`block_frame`,
  :func:`flange_frame`, :func:`board_frame`, :func:`register`) of probe points, :func:`run`, :func:`report`,
  :func:`detect`, :func:`calibrate_camera`, whose results wrap the documents the ``handeye``
  command prints with ``--json``.

Errors are exceptions carrying the tool's message: :class:`InputError` (bad input),
:class:`DegenerateError`, :class:`InconsistentError` (all ``ValueError``), and
``FileNotFoundError`` for a missing file.
"""

from ._handeye import (
    Average,
    BlockFrame,
    CALIB_HAND_EYE_ANDREFF,
    CALIB_HAND_EYE_DANIILIDIS,
    CALIB_HAND_EYE_HORAUD,
    CALIB_HAND_EYE_PARK,
    CALIB_HAND_EYE_TSAI,
    CALIB_ROBOT_WORLD_HAND_EYE_LI,
    CALIB_ROBOT_WORLD_HAND_EYE_SHAH,
    CameraCalibration,
    DegenerateError,
    Detection,
    Fit,
    FlangeFrame,
    HandEyeResult,
    InconsistentError,
    InputError,
    Registration,
    RunResult,
    StaticChain,
    Transform,
    __version__,
    average,
    block_frame,
    board_frame,
    calibrate_camera,
    calibrate_hand_eye,
    calibrate_robot_world_hand_eye,
    detect,
    fit,
    flange_frame,
    register,
    report,
    run,
    solve_axxb,
    solve_axyb,
    static_chain,
)

def fit_plane(points, **options):
    """A plane fitted to probe points: ``fit("plane", points, **options)``."""
    return fit("plane", points, **options)


def fit_line(points, **options):
    """A line fitted to probe points: ``fit("line", points, **options)``."""
    return fit("line", points, **options)


def fit_sphere(points, **options):
    """A sphere fitted to probe points: ``fit("sphere", points, **options)``."""
    return fit("sphere", points, **options)


def fit_circle(points, **options):
    """A circle in 3-D fitted to probe points: ``fit("circle", points, **options)``."""
    return fit("circle", points, **options)


def fit_cylinder(points, **options):
    """A cylinder fitted to probe points: ``fit("cylinder", points, **options)``."""
    return fit("cylinder", points, **options)


def fit_cone(points, **options):
    """A cone fitted to probe points: ``fit("cone", points, **options)``."""
    return fit("cone", points, **options)


__all__ = [
    "Average",
    "BlockFrame",
    "CALIB_HAND_EYE_ANDREFF",
    "CALIB_HAND_EYE_DANIILIDIS",
    "CALIB_HAND_EYE_HORAUD",
    "CALIB_HAND_EYE_PARK",
    "CALIB_HAND_EYE_TSAI",
    "CALIB_ROBOT_WORLD_HAND_EYE_LI",
    "CALIB_ROBOT_WORLD_HAND_EYE_SHAH",
    "CameraCalibration",
    "DegenerateError",
    "Detection",
    "Fit",
    "FlangeFrame",
    "HandEyeResult",
    "InconsistentError",
    "InputError",
    "Registration",
    "RunResult",
    "StaticChain",
    "Transform",
    "__version__",
    "average",
    "block_frame",
    "board_frame",
    "calibrate_camera",
    "calibrate_hand_eye",
    "calibrate_robot_world_hand_eye",
    "detect",
    "fit",
    "fit_circle",
    "fit_cone",
    "fit_cylinder",
    "fit_line",
    "fit_plane",
    "fit_sphere",
    "flange_frame",
    "register",
    "report",
    "run",
    "solve_axxb",
    "solve_axyb",
    "static_chain",
]
