"""Saving animations by suffix: GIF through Pillow always, MP4 through FFmpeg when present."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from coordspace.exceptions import CoordspaceError, ModelError

__all__ = ["WriterUnavailableError", "save_animation"]


class WriterUnavailableError(CoordspaceError, RuntimeError):
    """The movie writer a file's suffix needs is not installed.

    Attributes:
        writer: The writer, e.g. ``"ffmpeg"``.
        path: The file that was to be written.
    """

    def __init__(self, writer: str, path: str | Path):
        self.writer = writer
        self.path = str(path)
        super().__init__(f"{self.path}: writing {Path(path).suffix} needs {writer}, which is not "
                         f"installed: install {writer} or save as .gif (Pillow)")


def _pillow_writer(fps: float):
    """matplotlib's Pillow writer, fed frames already rendered, on one shared palette."""
    from matplotlib.animation import PillowWriter
    from PIL import Image

    class _Writer(PillowWriter):
        palette = None

        def add_frame(self, rgba: np.ndarray) -> None:
            image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]), "RGB")
            if self.palette is None:  # one palette for every frame keeps the deltas small
                self.palette = image.quantize(255, method=Image.Quantize.MEDIANCUT)
            self._frames.append(image.quantize(palette=self.palette, dither=Image.Dither.NONE))

    return _Writer(fps=fps)


def _ffmpeg_writer(fps: float):
    """matplotlib's FFmpeg writer (H.264, yuv420p), fed frames already rendered."""
    from matplotlib.animation import FFMpegWriter

    class _Writer(FFMpegWriter):
        def add_frame(self, rgba: np.ndarray) -> None:
            self._proc.stdin.write(np.ascontiguousarray(rgba).tobytes())

    return _Writer(fps=fps, codec="h264",
                   extra_args=["-pix_fmt", "yuv420p", "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2"])


def save_animation(anim, path: str | Path, dpi: float = 80, fps: float | None = None) -> Path:
    """Write an animation by suffix, whole or not at all (temporary file, then rename).

    ``.gif`` goes through matplotlib's Pillow writer (always available), ``.mp4`` through
    its FFmpeg writer when ``matplotlib.animation.writers.is_available("ffmpeg")``. An
    animation from :func:`animate` is rendered once in the background and then only its
    moving artists per frame (:meth:`AnimationScene.render`); any other ``FuncAnimation``
    goes through ``anim.save``.

    Args:
        anim: A ``FuncAnimation`` (from :func:`animate`).
        path: Target file, ending in ``.gif`` or ``.mp4``.
        dpi: Resolution [dots per inch]; 80 gives about 480 × 280 px for the default figure.
        fps: Frames per second; default the animation's.

    Raises:
        ModelError: The suffix is neither ``.gif`` nor ``.mp4``.
        WriterUnavailableError: ``.mp4`` without FFmpeg.
    """
    from matplotlib.animation import writers

    from coordspace.io.atomic import atomic_path

    path = Path(path)
    scene = getattr(anim, "scene", None)
    rate = fps if fps is not None else (scene.fps if scene is not None else 30.0)
    if not (np.isfinite(rate) and rate > 0):
        raise ModelError("fps", rate, "must be > 0 [1/s]")
    suffix = path.suffix.lower()
    if suffix == ".gif":
        writer = _pillow_writer(rate)
    elif suffix == ".mp4":
        if not writers.is_available("ffmpeg"):
            raise WriterUnavailableError("ffmpeg", path)
        writer = _ffmpeg_writer(rate)
    else:
        raise ModelError("path", str(path), "must end in .gif (Pillow) or .mp4 (FFmpeg)")
    with atomic_path(path) as tmp:
        if scene is None:
            anim.save(tmp, writer=writer, dpi=dpi)
        else:
            with writer.saving(scene.figure, tmp, dpi):
                for rgba in scene.render(dpi):
                    writer.add_frame(rgba)
    return path
