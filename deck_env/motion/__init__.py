"""Ship motion records: the data layer the environment replays.

:class:`MotionRecord` holds uniformly sampled six-DOF motion; :func:`synthesize` makes SCONE-like
records from sea spectra and ship-response physics; :func:`load_motion` / :func:`save_motion` read
and write files.
"""

from deck_env.motion.record import (
    ANGULAR_DOFS,
    DOF_UNITS,
    DOFS,
    LINEAR_DOFS,
    QUANTITIES,
    MotionMetadata,
    MotionRecord,
    PointMotion,
)

__all__ = [
    "ANGULAR_DOFS",
    "DOFS",
    "DOF_UNITS",
    "LINEAR_DOFS",
    "QUANTITIES",
    "MotionMetadata",
    "MotionRecord",
    "PointMotion",
]
