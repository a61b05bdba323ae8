"""Render one episode of an agent to an animated GIF, an MP4 video or numbered PNG frames.

Uses the env's ``render_mode="rgb_array"`` (deck motion history, forecast, glideslope, aircraft)
and matplotlib: ``PillowWriter`` for GIFs, ``FFMpegWriter`` for MP4 (an ``ffmpeg`` binary: the
one ``imageio-ffmpeg`` ships when it is installed, the ``plots`` extra's, else one on the ``PATH``;
:func:`check_output` says so before any work), ``imsave`` for PNG frames. A frame set
is written as a whole (:class:`predictor._lib.atomic_io.ReportSet`): the earlier run's frames in the
folder are replaced, not mixed with the new ones, and every frame carries the run id.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import Agent
from agents.evaluation import TEST_SEEDS, EpisodeRecord, make_env, run_episode
from predictor._lib.atomic_io import ReportSet, atomic_path, check_writable_dir, check_writable_file

#: Output suffixes written as one file (others name a folder of PNG frames).
VIDEO_SUFFIXES: tuple[str, ...] = (".gif", ".mp4")
#: Frame file names in a folder.
FRAME_PATTERN = "frame_*.png"


def use_bundled_ffmpeg() -> str | None:
    """Point matplotlib at ``imageio-ffmpeg``'s ``ffmpeg`` binary when that package is installed
    and matplotlib finds no ``ffmpeg`` of its own; the path used, or ``None``."""
    import matplotlib
    from matplotlib import animation

    if animation.writers.is_available("ffmpeg"):
        return str(matplotlib.rcParams["animation.ffmpeg_path"])
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:  # the package without a binary for this platform
        return None
    matplotlib.rcParams["animation.ffmpeg_path"] = exe
    return exe if animation.writers.is_available("ffmpeg") else None


def check_output(output: str | os.PathLike) -> Path:
    """Check ``play``'s output before any work: a ``.gif`` or ``.mp4`` file that can be written
    (for MP4, an ``ffmpeg``: :func:`use_bundled_ffmpeg`, else the ``PATH``'s), else a folder for
    PNG frames."""
    out = Path(output)
    suffix = out.suffix.lower()
    if suffix == ".mp4" and use_bundled_ffmpeg() is None:
        raise ValueError(f"writing {out} needs ffmpeg, which was not found: install the plots "
                         "extra (pip install 'deck-landing[plots]', which brings imageio-ffmpeg) "
                         "or a system ffmpeg (e.g. apt-get install ffmpeg), or write a GIF with "
                         "-o episode.gif (or PNG frames with -o FOLDER)")
    if suffix in VIDEO_SUFFIXES:
        return check_writable_file(out, "output file")
    return check_writable_dir(out)


def record_frames(
    agent: Agent, env_kwargs: Mapping[str, Any] | None = None, seed: int = TEST_SEEDS[0],
    max_frames: int | None = None, env_id: str = "DeckLanding-v0",
) -> tuple[EpisodeRecord, list[np.ndarray]]:
    """Run one episode of ``env_id``'s env with ``render_mode="rgb_array"``; return its record
    and frames."""
    kw = dict(env_kwargs or {})
    kw["render_mode"] = "rgb_array"
    env = make_env(kw, env_id=env_id)
    frames: list[np.ndarray] = []

    def grab(e: Any) -> None:
        if max_frames is None or len(frames) < max_frames:
            frames.append(np.asarray(e.render()))

    try:
        agent.bind(env)
        record = run_episode(env, agent, seed, on_step=grab)
    finally:
        env.close()
    return record, frames


def _write_animation(frames: list[np.ndarray], path: Path, fps: float, writer: Any) -> Path:
    """Write frames (H x W x 3 uint8) to ``path`` with the matplotlib animation writer class
    ``writer(fps)`` (atomically: nothing is left at ``path`` if it fails)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h, w = frames[0].shape[:2]
    dpi = 100
    fig = plt.figure(figsize=(w / dpi, h / dpi), dpi=dpi)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    image = ax.imshow(frames[0])
    try:
        with atomic_path(path) as tmp, writer(fps).saving(fig, str(tmp), dpi) as saving:
            for frame in frames:
                image.set_data(frame)
                saving.grab_frame()
    finally:
        plt.close(fig)
    return path


#: The frame rates a GIF or MP4 is written at [1/s] (a GIF stores each frame's duration in
#: hundredths of a second as a 16-bit number: at most 655 s per frame).
FPS_RANGE: tuple[float, float] = (0.1, 100.0)


def check_fps(fps: Any, name: str = "fps") -> float:
    """``fps`` as a float within :data:`FPS_RANGE`, else ``ValueError`` naming ``name``."""
    from predictor.base import check_in_range

    return check_in_range(name, fps, *FPS_RANGE, what="frame rate")


def _check_frames(frames: list[np.ndarray], fps: float) -> None:
    if not frames:
        raise ValueError("no frames to write")
    check_fps(fps)


def write_gif(frames: list[np.ndarray], path: str | os.PathLike, fps: float = 4.0) -> Path:
    """Write frames (H x W x 3 uint8) as an animated GIF with matplotlib's ``PillowWriter``."""
    from matplotlib.animation import PillowWriter

    _check_frames(frames, fps)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _write_animation(frames, path, fps, lambda f: PillowWriter(fps=f))


def write_mp4(frames: list[np.ndarray], path: str | os.PathLike, fps: float = 4.0) -> Path:
    """Write frames (H x W x 3 uint8) as an H.264 MP4 with matplotlib's ``FFMpegWriter``
    (``ValueError`` if ffmpeg is missing, see :func:`check_output`); even width and height for
    yuv420p, which every player decodes."""
    from matplotlib.animation import FFMpegWriter

    _check_frames(frames, fps)
    path = check_output(path)
    return _write_animation(frames, path, fps, lambda f: FFMpegWriter(
        fps=f, codec="libx264", extra_args=["-pix_fmt", "yuv420p", "-vf",
                                            "pad=ceil(iw/2)*2:ceil(ih/2)*2"]))


def write_frames(frames: list[np.ndarray], directory: str | os.PathLike) -> list[Path]:
    """Write frames as ``frame_0000.png``, ``frame_0001.png``, ... in ``directory``, as one
    set: frames of an earlier run there are replaced (other files are left alone), and only
    once every new frame is written; each frame carries the run id in its PNG text chunks."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not frames:
        raise ValueError("no frames to write")
    d = Path(directory)
    names = [f"frame_{i:04d}.png" for i in range(len(frames))]
    with ReportSet(d) as rs:
        for name, frame in zip(names, frames, strict=True):
            plt.imsave(rs.path(name), frame, metadata=rs.png_metadata)
        for old in d.glob(FRAME_PATTERN):
            if old.name not in names:
                rs.remove(old.name)
    return [d / n for n in names]


def play(
    agent: Agent,
    output: str | os.PathLike,
    env_kwargs: Mapping[str, Any] | None = None,
    seed: int = TEST_SEEDS[0],
    fps: float = 4.0,
    max_frames: int | None = None,
    env_id: str = "DeckLanding-v0",
) -> tuple[EpisodeRecord, list[Path]]:
    """Render an episode of ``env_id``'s env: ``output`` ending in ``.gif`` -> a GIF, ``.mp4``
    -> a video (needs ffmpeg), otherwise a folder of PNGs. The output is checked
    (:func:`check_output`) first."""
    check_fps(fps)
    check_output(output)
    record, frames = record_frames(agent, env_kwargs, seed=seed, max_frames=max_frames,
                                   env_id=env_id)
    suffix = Path(output).suffix.lower()
    if suffix == ".gif":
        return record, [write_gif(frames, output, fps=fps)]
    if suffix == ".mp4":
        return record, [write_mp4(frames, output, fps=fps)]
    return record, write_frames(frames, output)
