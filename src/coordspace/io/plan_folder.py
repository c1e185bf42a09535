"""One output folder is one run: staged beside the target, moved in whole, sealed by a manifest.

Every folder coordspace writes (a plan, a map, the demo, a report) is built in a hidden
temporary sibling (``.NAME.staging-XXXX``) and only moved into place when every file is
written. A new target folder is one ``rename``. Into an existing folder the files move one by
one, so the manifest is removed first and written last: ``manifest.json`` lists every file of
the run with its size and SHA-256, and :func:`check_manifest` (which ``coordspace verify``
calls) refuses a folder whose files are not those of one run. Files that an earlier run of
coordspace wrote there and this run did not (a stale ``comparison.csv``) are removed; other
files of the user's are left alone. On any exception, SIGINT or SIGTERM included, the staging
folder is removed and the target is untouched (or, at worst, left without a manifest).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
import time
import uuid
from collections.abc import Iterator
from pathlib import Path

from coordspace.exceptions import FolderError

__all__ = [
    "MANIFEST_NAME",
    "OUTPUT_NAMES",
    "PLAN_FORMAT",
    "FolderError",
    "check_manifest",
    "staged_folder",
]

PLAN_FORMAT = "coordspace-plan/1"
"""The plan folder's format, in ``summary.json`` (``format``): its files, columns and units."""

MANIFEST_NAME = "manifest.json"
"""The manifest's file name inside an output folder."""

OUTPUT_NAMES = frozenset({
    "scenario.yaml", "trajectory.csv", "trajectory.json", "summary.json", "comparison.csv",
    "torques.png", "joint_velocities.png", "path_speeds.png", "phase_plane.png",
    "cspace.png", "dr_space.png", "boundary.png", "map.npz", "workspace.png",
    "animation.gif", "report.html",
})
"""Names of the files coordspace writes into an output folder (stale ones are removed)."""

_FORMAT = "coordspace-manifest/1"


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _write_manifest(folder: Path, names: list[str], run_id: str) -> None:
    from coordspace._version import __version__

    files = {name: {"bytes": (folder / name).stat().st_size, "sha256": _sha256(folder / name)}
             for name in sorted(names)}
    text = json.dumps({"format": _FORMAT, "run_id": run_id, "coordspace": __version__,
                       "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                       "files": files}, indent=1) + "\n"
    tmp = folder / f".{MANIFEST_NAME}.tmp-{run_id}"
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, folder / MANIFEST_NAME)


def _previous_names(target: Path) -> set[str]:
    with contextlib.suppress(OSError, ValueError, AttributeError, TypeError):
        data = json.loads((target / MANIFEST_NAME).read_text(encoding="utf-8"))
        return {str(name) for name in data["files"] if "/" not in str(name)}
    return set()


def _commit(staging: Path, target: Path, run_id: str) -> None:
    names = sorted(p.name for p in staging.iterdir() if p.is_file() and p.name != MANIFEST_NAME)
    _write_manifest(staging, names, run_id)
    if not target.exists():
        os.rename(staging, target)
        return
    if target.resolve() != Path.cwd().resolve():  # an empty folder is replaced whole
        with contextlib.suppress(OSError):
            target.rmdir()
            os.rename(staging, target)
            return
    # an existing folder: unseal it, remove what an earlier run wrote, move the files in,
    # seal it again
    stale = (_previous_names(target) | OUTPUT_NAMES) - set(names)
    with contextlib.suppress(FileNotFoundError):
        (target / MANIFEST_NAME).unlink()
    for name in stale:
        path = target / name
        if path.is_file() or path.is_symlink():
            path.unlink()
    for name in names:
        os.replace(staging / name, target / name)
    os.replace(staging / MANIFEST_NAME, target / MANIFEST_NAME)
    shutil.rmtree(staging, ignore_errors=True)


@contextlib.contextmanager
def staged_folder(target: str | Path) -> Iterator[Path]:
    """Yield a temporary folder to write a run's files into; move them to ``target`` at the end.

    Raises:
        FolderError: ``target`` exists and is not a folder, or its parent cannot be written.
    """
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise FolderError(target, "exists and is not a folder; choose another output folder")
    parent = target.absolute().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{target.absolute().name}.staging-",
                                        dir=parent))
    except OSError as exc:
        raise FolderError(target, f"cannot write beside it: {exc.strerror or exc}") from None
    os.chmod(staging, 0o777 & ~_umask())
    try:
        yield staging
        _commit(staging, target, uuid.uuid4().hex)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_manifest(folder: str | Path, required: tuple[str, ...] = ()) -> dict:
    """Check that ``folder`` holds the complete, unaltered output of one run.

    Args:
        folder: An output folder written by coordspace.
        required: File names the manifest must list.

    Returns:
        The manifest (``run_id``, ``coordspace``, ``written_utc``, ``files``).

    Raises:
        FolderError: No manifest (an incomplete or interrupted write, or a folder from
            coordspace before 0.2), a file missing, altered or not listed.
    """
    folder = Path(folder)
    path = folder / MANIFEST_NAME
    if not path.is_file():
        raise FolderError(folder, f"has no {MANIFEST_NAME}, so its files are not known to be "
                                  "one complete run (an interrupted write, or a folder not "
                                  "written by coordspace plan); plan it again")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        files = data["files"]
        if data.get("format") != _FORMAT or not isinstance(files, dict):
            raise TypeError(data.get("format"))  # caught below: not a manifest
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        raise FolderError(folder, f"{MANIFEST_NAME} is not a coordspace manifest "
                                  f"({_FORMAT})") from None
    for name in required:
        if name not in files:
            raise FolderError(folder, f"{name} is not part of the run its {MANIFEST_NAME} "
                                      "describes; plan it again")
    for name, entry in files.items():
        file = folder / str(name)
        try:
            size, digest = int(entry["bytes"]), str(entry["sha256"])
        except (KeyError, TypeError, ValueError):
            raise FolderError(folder, f"{MANIFEST_NAME}: malformed entry for "
                                      f"{str(name)[:80]!r}") from None
        if not file.is_file():
            raise FolderError(folder, f"{name} of the run is missing; plan it again")
        if file.stat().st_size != size or _sha256(file) != digest:
            raise FolderError(folder, f"{name} is not the file of run {data.get('run_id')} "
                                      f"(changed since it was written, or from another "
                                      "run); plan it again")
    return data
