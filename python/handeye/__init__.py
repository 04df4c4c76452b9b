"""handeye: hand-eye calibration (docs/python.md).

Two APIs over the same Rust library:

* OpenCV-compatible functions, same arguments, forms and constants as ``cv2``:
  :func:`calibrate_hand_eye`, :func:`calibrate_robot_world_hand_eye`, ``CALIB_HAND_EYE_*``,
  ``CALIB_ROBOT_WORLD_HAND_EYE_*``.
* The library as objects: :class:`Transform` (frames in its name), :func:`solve_axxb`,
  :func:`solve_axyb`, :func:`run`, :func:`detect`, :func:`calibrate_camera`, whose results
  wrap the documents the ``handeye`` command prints with ``--json``.

Errors are exceptions carrying the tool's message: :class:`InputError` (bad input),
:class:`DegenerateError`, :class:`InconsistentError` (all ``ValueError``), and
``FileNotFoundError`` for a missing file.
"""

from ._handeye import (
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
    HandEyeResult,
    InconsistentError,
    InputError,
    RunResult,
    Transform,
    __version__,
    calibrate_camera,
    calibrate_hand_eye,
    calibrate_robot_world_hand_eye,
    detect,
    run,
    solve_axxb,
    solve_axyb,
)

__all__ = [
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
    "HandEyeResult",
    "InconsistentError",
    "InputError",
    "RunResult",
    "Transform",
    "__version__",
    "calibrate_camera",
    "calibrate_hand_eye",
    "calibrate_robot_world_hand_eye",
    "detect",
    "run",
    "solve_axxb",
    "solve_axyb",
]
