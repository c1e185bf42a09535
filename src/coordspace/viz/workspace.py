"""Figures of the workspace: both arms as capsules over their end-effector paths.

Also the text helpers every figure uses for what the user wrote (robot and scenario names):
:func:`plain_text` shows it literally, :func:`font_families` and :func:`with_fonts` give
matplotlib fonts that cover it where any installed font does, and :func:`check_glyphs`
says once when none does.
"""

from __future__ import annotations

import functools
import logging
import unicodedata
import warnings
from collections.abc import Callable, Sequence

import numpy as np

from coordspace.scenario import Scenario

__all__ = [
    "FALLBACK_FONTS",
    "capsule_outline",
    "check_glyphs",
    "font_families",
    "missing_glyphs",
    "name_font",
    "plain_text",
    "plot_arm",
    "plot_workspace",
    "robot_label",
    "with_fonts",
]

logger = logging.getLogger(__name__)

ROBOT_COLORS = ("tab:blue", "tab:orange")

FALLBACK_FONTS = (
    "Noto Sans CJK JP", "Noto Sans CJK SC", "Noto Sans CJK TC", "Noto Sans CJK KR",
    "Source Han Sans", "Droid Sans Fallback", "WenQuanYi Zen Hei", "WenQuanYi Micro Hei",
    "IPAGothic", "Noto Sans", "Noto Sans Symbols", "Noto Sans Symbols2", "Noto Emoji",
    "Symbola", "Unifont",
)
"""Fonts tried, in order, for characters the default font lacks (CJK, symbols, emoji), where
installed; none is required. Debian's ``fonts-noto-cjk`` gives the first four."""

_GLYPH_WARNING = r"Glyph \d+ .* missing from font"
_NOTICE_GIVEN = False


def font_families() -> list[str]:
    """matplotlib's ``font.family`` followed by every installed :data:`FALLBACK_FONTS`.

    matplotlib (≥ 3.6) takes each character from the first family in the list that has it.
    """
    import matplotlib

    return _families(tuple(matplotlib.rcParams["font.family"]))


@functools.lru_cache(maxsize=8)
def _families(base: tuple[str, ...]) -> list[str]:
    from matplotlib import font_manager

    installed = {f.name for f in font_manager.fontManager.ttflist}
    return [*base, *(f for f in FALLBACK_FONTS if f in installed and f not in base)]


@functools.lru_cache(maxsize=8)
def _coverage(families: tuple[str, ...]) -> frozenset[int]:
    """Every code point some font of ``families`` has."""
    from matplotlib import font_manager

    covered: set[int] = set()
    for family in families:
        try:
            path = font_manager.findfont(font_manager.FontProperties(family=[family]),
                                         fallback_to_default=False)
        except ValueError:
            continue
        covered.update(font_manager.get_font(path).get_charmap())
    return frozenset(covered)


def missing_glyphs(*texts: str) -> str:
    """Characters of ``texts`` that no font of :func:`font_families` has ('' when none)."""
    covered = _coverage(tuple(font_families()))
    return "".join(dict.fromkeys(
        c for text in texts for c in str(text)
        if ord(c) not in covered and not c.isspace() and unicodedata.category(c)[0] != "C"))


def check_glyphs(*texts: str) -> str:
    """:func:`missing_glyphs` of ``texts``, with one notice the first time there are any.

    The notice (logged once per process, at warning level) names the characters and a font
    that covers them; from then on matplotlib's own warning for every missing glyph (one per
    character and drawing) is silenced, since the notice said it. The characters still
    show, as boxes. Figure functions pass every name they show at once, so that the one
    notice names them all.
    """
    global _NOTICE_GIVEN

    missing = missing_glyphs(*texts)
    if missing:
        warnings.filterwarnings("ignore", message=_GLYPH_WARNING, category=UserWarning)
        if not _NOTICE_GIVEN:
            _NOTICE_GIVEN = True
            shown = " ".join(missing[:12]) + (" …" if len(missing) > 12 else "")
            logger.warning(
                "figures: no installed font has the characters %s of the names; they show as "
                "boxes (install a font that covers them, e.g. Debian's fonts-noto-cjk for "
                "Chinese, Japanese and Korean)", shown)
    return missing


def name_font() -> dict:
    """Keywords that give names :func:`font_families` on text that already exists.

    An axes' title and labels keep the fonts of their creation: ``ax.set_title(text,
    **name_font())``.
    """
    return {"fontfamily": font_families()}


def with_fonts(func: Callable) -> Callable:
    """Decorate a figure function: the text it creates uses :func:`font_families`.

    Text created before (the title and labels of an axes passed in) needs
    :func:`name_font`.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        import matplotlib

        families = font_families()
        if families == list(matplotlib.rcParams["font.family"]):
            return func(*args, **kwargs)
        with matplotlib.rc_context({"font.family": families}):
            return func(*args, **kwargs)

    return wrapper


def plain_text(text: str) -> str:
    """User text (names) as matplotlib shows it literally: ``$`` would start mathtext.

    Characters no installed font has are noted once (:func:`check_glyphs`).
    """
    check_glyphs(text)
    return str(text).replace("$", r"\$")


def robot_label(r: int, name: str) -> str:
    """``robot 1 (left)``: the robot's number (0-based ``r``) and its name as written."""
    return f"robot {r + 1} ({plain_text(name)})"


def capsule_outline(p: np.ndarray, q: np.ndarray, radius: float, n: int = 24) -> np.ndarray:
    """Outline of the capsule around segment p–q [m], shape (2n+1, 2), closed."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    d = q - p
    angle = np.arctan2(d[1], d[0]) if np.any(d) else 0.0
    half = np.linspace(-np.pi / 2, np.pi / 2, n)
    cap_q = q + radius * np.stack((np.cos(angle + half), np.sin(angle + half)), axis=1)
    cap_p = p + radius * np.stack((np.cos(angle + np.pi + half), np.sin(angle + np.pi + half)),
                                  axis=1)
    outline = np.vstack((cap_q, cap_p))
    return np.vstack((outline, outline[:1]))


def plot_arm(ax, arm, q: np.ndarray, color: str, alpha: float = 0.35, label: str | None = None):
    """Draw one arm configuration (capsules and joint points); returns the artists."""
    pts = arm.forward_kinematics(np.asarray(q, float))
    artists = []
    for j, radius in enumerate(arm.radii):
        if radius > 0:
            o = capsule_outline(pts[j], pts[j + 1], radius)
            artists += ax.fill(o[:, 0], o[:, 1], color=color, alpha=alpha, lw=0)
    artists += ax.plot(pts[:, 0], pts[:, 1], "-o", color=color, lw=1.5, ms=3, label=label)
    return artists


@with_fonts
def plot_workspace(
    scenario: Scenario,
    positions: Sequence[tuple[float, float]] = ((0.0, 0.0), (1.0, 1.0)),
    ax=None,
):
    """Both robots' paths, with the arms drawn at the given (s1, s2) positions.

    A 3-D scenario (``scenario.dimension == 3``, arms from URDF) is drawn in 3-D by
    :func:`coordspace.viz.workspace3d.plot_workspace_3d`: ``ax`` must then be a 3-D axes
    (``fig.add_subplot(projection="3d")``), or None for a new figure with one.

    Args:
        scenario: The scenario.
        positions: (s1, s2) pairs at which to draw the arms; default start and goal.
        ax: Matplotlib axes (3-D for a 3-D scenario); a new figure when None.

    Returns:
        The list of artists drawn.

    Raises:
        ModelError: A 2-D axes for a 3-D scenario.
    """
    import matplotlib.pyplot as plt

    if scenario.dimension == 3:
        from coordspace.viz.workspace3d import plot_workspace_3d

        return plot_workspace_3d(scenario, positions, ax)
    check_glyphs(scenario.name, *(task.name for task in scenario.robots))
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    artists = []
    s = np.linspace(0.0, 1.0, 200)
    for r, task in enumerate(scenario.robots):
        color = ROBOT_COLORS[r]
        path = task.path.position(s)
        artists += ax.plot(path[:, 0], path[:, 1], "--", color=color, lw=1,
                           label=f"{robot_label(r, task.name)}: path, start ▶, goal ■")
        artists += ax.plot(*path[0], ">", color=color, ms=7)
        artists += ax.plot(*path[-1], "s", color=color, ms=6)
        for k, pos in enumerate(positions):
            q = task.joint_path.q(pos[r])
            artists += plot_arm(ax, task.arm, q, color, alpha=0.15 + 0.3 * (k == 0))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(plain_text(scenario.name), fontsize=9, **name_font())
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    return artists
