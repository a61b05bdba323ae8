"""Ship motion records: the data layer the environment replays.

:class:`MotionRecord` holds uniformly sampled six-DOF motion; :func:`synthesize` makes SCONE-like
records from sea spectra and ship-response physics; :func:`load_motion` / :func:`save_motion` read
and write files (:func:`load_motion_segments` splits a file at gaps and time restarts);
:func:`record_series` extracts one channel (a DOF or the deck-point height ``"deck_z"``) and
:func:`benchmark_series` hands records to the predictor benchmark.
"""

from deck_env.motion.benchmark_input import benchmark_series
from deck_env.motion.hulls import HULLS, Hull, get_hull
from deck_env.motion.io import (
    FRAMES,
    HAKUSAN_COLUMNS,
    MotionFileWarning,
    check_loader_options,
    default_hakusan_path,
    load_hakusan,
    load_motion,
    load_motion_segments,
    save_motion,
)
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
from deck_env.motion.series import DECK_Z, SERIES_CHANNELS, record_series
from deck_env.motion.spectrum import SEA_STATES, SeaState, jonswap
from deck_env.motion.summary import format_summary, summarize
from deck_env.motion.synthesis import (
    CARRIER_CONDITIONS,
    CONDITION_NAMES,
    CONDITIONS,
    Condition,
    conditions_for,
    scone_like_set,
    synthesize,
    wave_elevation,
)

__all__ = [
    "ANGULAR_DOFS",
    "CARRIER_CONDITIONS",
    "CONDITIONS",
    "CONDITION_NAMES",
    "Condition",
    "DECK_Z",
    "DOFS",
    "DOF_UNITS",
    "FRAMES",
    "HAKUSAN_COLUMNS",
    "HULLS",
    "Hull",
    "LINEAR_DOFS",
    "QUANTITIES",
    "SEA_STATES",
    "SERIES_CHANNELS",
    "MotionFileWarning",
    "MotionMetadata",
    "MotionRecord",
    "PointMotion",
    "SeaState",
    "benchmark_series",
    "check_loader_options",
    "conditions_for",
    "default_hakusan_path",
    "format_summary",
    "get_hull",
    "jonswap",
    "load_hakusan",
    "load_motion",
    "load_motion_segments",
    "record_series",
    "save_motion",
    "scone_like_set",
    "summarize",
    "synthesize",
    "wave_elevation",
]
from deck_env.motion.sensor import (  # noqa: E402
    SENSOR_NOISE_PRESETS,
    SensorNoise,
    get_sensor_noise,
    measure,
)

__all__ += ["SENSOR_NOISE_PRESETS", "SensorNoise", "get_sensor_noise", "measure"]
