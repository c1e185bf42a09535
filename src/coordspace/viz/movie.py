"""Rendering animations by format: GIF through Pillow always, MP4 through FFmpeg when present.

:func:`render_animation` returns the file's bytes (it renders into a scratch folder); the
caller writes them (:func:`coordspace.workflow.save_animation` does, whole or not at all).

Before anything is rendered, the memory and the size of the file are estimated from the
frame count and the pixel size and checked against a :class:`~coordspace.budget.Budget`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.exceptions import ModelError, WriterUnavailableError

__all__ = [
    "GIF_MIN_CENTISECONDS",
    "MovieEstimate",
    "WriterUnavailableError",
    "estimate_movie",
    "frame_interval",
    "render_animation",
]

GIF_MIN_CENTISECONDS = 2
"""Shortest GIF frame [cs] written: browsers show frames of 0 or 1 cs for 10 cs."""




def frame_interval(suffix: str, fps: float) -> float:
    """How long each frame shows [s] in a file of ``suffix`` written at ``fps``, as stored.

    A GIF stores whole centiseconds: ``round(100 / fps)``, at least
    :data:`GIF_MIN_CENTISECONDS` (30 fps is written as 3 cs, i.e. 33.3 fps). An MP4 stores
    the rate itself: 1 / fps.
    """
    if not (np.isfinite(fps) and fps > 0):
        raise ModelError("fps", fps, "must be > 0 [1/s]")
    if suffix.lower() == ".gif":
        return max(GIF_MIN_CENTISECONDS, round(100.0 / fps)) / 100.0
    return 1.0 / fps


@dataclass(frozen=True)
class MovieEstimate:
    """What writing a movie takes, estimated before rendering.

    Attributes:
        frames: Number of frames.
        width: Width of a frame [px].
        height: Height of a frame [px].
        dpi: Resolution [dots per inch].
        memory_bytes: Working memory [bytes].
        output_bytes: Size of the file [bytes].
    """

    frames: int
    width: int
    height: int
    dpi: float
    memory_bytes: float
    output_bytes: float

    @property
    def what(self) -> str:
        """``the animation (120 frames of 480×280 px at dpi 80)``."""
        return (f"the animation ({self.frames} frames of {self.width}×{self.height} px at dpi "
                f"{self.dpi:g})")


def estimate_movie(n_frames: int, figsize: tuple[float, float], dpi: float,
                   suffix: str) -> MovieEstimate:
    """Memory and file size of a movie of ``n_frames`` frames of ``figsize`` [in] at ``dpi``.

    GIF: the writer holds every frame until the end, and Pillow's encoder a copy of each:
    about 2.5 bytes per pixel and frame, plus 32 per pixel for the RGBA canvas, its
    background and the frame in flight (measured: 2.3 per pixel and frame, 40 MB for 120
    frames at 480×280 px, 330 MB at 1440×840 px). MP4: the frames stream to FFmpeg, whose
    H.264 encoder keeps some 40 frames of look-ahead: about 100 bytes per pixel beside the
    canvas's 32. The file: half a byte per pixel for the first frame and 0.05 for each
    further one (the frames differ in the moving parts only; measured 0.01 to 0.03).
    """
    width, height = (max(1, math.ceil(float(size) * dpi)) for size in figsize)
    pixels = float(width) * float(height)
    per_pixel = 2.5 * n_frames + 32.0 if suffix.lower() == ".gif" else 132.0
    return MovieEstimate(int(n_frames), width, height, float(dpi), pixels * per_pixel,
                         pixels * (0.5 + 0.05 * max(n_frames - 1, 0)))


def _pillow_writer(fps: float, interval: float):
    """matplotlib's Pillow writer, fed frames already rendered, on one shared palette.

    Each frame shows ``interval`` [s] (whole centiseconds).
    """
    from matplotlib.animation import PillowWriter
    from PIL import Image

    class _Writer(PillowWriter):
        palette = None

        def add_frame(self, rgba: np.ndarray) -> None:
            image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]), "RGB")
            if self.palette is None:  # one palette for every frame keeps the deltas small
                self.palette = image.quantize(255, method=Image.Quantize.MEDIANCUT)
            self._frames.append(image.quantize(palette=self.palette, dither=Image.Dither.NONE))

        def finish(self) -> None:  # the duration as stored, not int(1000 / fps) truncated
            self._frames[0].save(self.outfile, save_all=True, append_images=self._frames[1:],
                                 duration=round(interval * 1000), loop=0)

    return _Writer(fps=fps)


def _ffmpeg_writer(fps: float):
    """matplotlib's FFmpeg writer (H.264, yuv420p), fed frames already rendered."""
    from matplotlib.animation import FFMpegWriter

    class _Writer(FFMpegWriter):
        def add_frame(self, rgba: np.ndarray) -> None:
            self._proc.stdin.write(np.ascontiguousarray(rgba).tobytes())

    return _Writer(fps=fps, codec="h264",
                   extra_args=["-pix_fmt", "yuv420p", "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2"])


def _frame_count(anim, scene) -> int:
    if scene is not None:
        return len(scene.frames)
    count = getattr(anim, "_save_count", None)  # a plain FuncAnimation's frames to save
    return int(count) if isinstance(count, (int, np.integer)) and count > 0 else 100


def render_animation(anim, suffix: str = ".gif", dpi: float = 80, fps: float | None = None,
                     budget: Budget = DEFAULT_BUDGET) -> bytes:
    """Render an animation as the bytes of a ``.gif`` or ``.mp4`` file.

    ``.gif`` goes through matplotlib's Pillow writer (always available), ``.mp4`` through
    its FFmpeg writer when ``matplotlib.animation.writers.is_available("ffmpeg")``. An
    animation from :func:`animate` is rendered once in the background and then only its
    moving artists per frame (:meth:`AnimationScene.render`); any other ``FuncAnimation``
    goes through ``anim.save``.

    The memory and the file size are estimated first (:func:`estimate_movie`) and checked
    against ``budget``; nothing is rendered when either is too large. The animation's pace
    readout ("8.6× slower") is drawn for the frame duration the file stores
    (:func:`frame_interval`: a GIF rounds it to whole centiseconds).

    Args:
        anim: A ``FuncAnimation`` (from :func:`animate`).
        suffix: ``.gif`` or ``.mp4``.
        dpi: Resolution [dots per inch]; 80 gives about 480 × 280 px for the default figure.
        fps: Frames per second; default the animation's.
        budget: Limits on memory and output (``Budget(force=True)`` lifts them).

    Raises:
        ModelError: The suffix is neither ``.gif`` nor ``.mp4``; ``dpi`` or ``fps`` ≤ 0.
        WriterUnavailableError: ``.mp4`` without FFmpeg.
        ResourceLimitError: The estimated memory or file size exceeds ``budget``.
    """
    import tempfile

    from matplotlib.animation import writers

    scene = getattr(anim, "scene", None)
    rate = fps if fps is not None else (scene.fps if scene is not None else 30.0)
    if not (np.isfinite(rate) and rate > 0):
        raise ModelError("fps", rate, "must be > 0 [1/s]")
    if isinstance(dpi, bool) or not isinstance(dpi, (int, float, np.number)) \
            or not (np.isfinite(dpi) and dpi > 0):
        raise ModelError("dpi", dpi, "must be a number > 0 [dots per inch]")
    suffix = str(suffix).lower()
    if suffix not in (".gif", ".mp4"):
        raise ModelError("suffix", suffix, "must be .gif (Pillow) or .mp4 (FFmpeg)")
    figure = scene.figure if scene is not None else anim._fig
    estimate = estimate_movie(_frame_count(anim, scene), tuple(figure.get_size_inches()),
                              float(dpi), suffix)
    hint = "lower --dpi"
    budget.check_memory(estimate.what, estimate.memory_bytes, hint=hint)
    budget.check_output(estimate.what, estimate.output_bytes, hint=hint)
    interval = frame_interval(suffix, rate)
    if suffix == ".gif":
        writer = _pillow_writer(rate, interval)
    else:
        if not writers.is_available("ffmpeg"):
            raise WriterUnavailableError("ffmpeg", f"an {suffix} file")
        writer = _ffmpeg_writer(rate)
    with tempfile.TemporaryDirectory(prefix="coordspace-movie-") as scratch:
        tmp = Path(scratch) / f"movie{suffix}"
        if scene is None:
            anim.save(tmp, writer=writer, dpi=dpi)
        else:
            shown = scene.frame_interval
            scene.frame_interval = interval  # the pace readout says what the file plays
            try:
                with writer.saving(scene.figure, tmp, dpi):
                    for rgba in scene.render(dpi):
                        writer.add_frame(rgba)
            finally:
                scene.frame_interval = shown
        return tmp.read_bytes()
