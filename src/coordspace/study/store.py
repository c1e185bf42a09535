"""A study's folder: every finished variant on disk as it completes, so that a run resumes.

Layout of DIR::

    study.json            the study's hash, its size and parameters, the coordspace version
    variants/000042.json  one row per finished variant, each written atomically
    results.csv           the table, once every variant has its row
    results.parquet       the same table (pyarrow)
    heatmap.png, best.md  the figures

A run on a DIR that holds another study's results (another hash: the study file, its
scenario or the scenario it names changed) is refused before any work; a row on disk whose
values are not its variant's is an error too, never mixed into the table.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from coordspace._version import __version__
from coordspace.exceptions import FolderError
from coordspace.io.atomic import atomic_path, write_text
from coordspace.study.result import StudyResult, cell_value

__all__ = ["STUDY_FILE", "StudyStore"]

#: The study's record in its folder.
STUDY_FILE = "study.json"
_VARIANTS = "variants"


def _same(a: object, b: object) -> bool:
    """Whether a stored value equals the study's (NaN equal to NaN; JSON lists as lists)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return cell_value(a) == cell_value(b)


class StudyStore:
    """The folder of one study: its record, its finished rows, its tables.

    Args:
        directory: The folder (created if missing).
        study: The :class:`~coordspace.study.spec.Study` it holds.

    Raises:
        FolderError: The folder holds another study's results, or is not a study folder.
    """

    def __init__(self, directory: str | Path, study):
        self.directory = Path(directory)
        self.study = study
        self.variants = self.directory / _VARIANTS
        if self.directory.exists() and not self.directory.is_dir():
            raise FolderError(str(self.directory), "is a file, not a folder; choose another -o")
        record = self.directory / STUDY_FILE
        if record.exists():
            self._check(record)
        elif self.directory.exists() and any(self.directory.iterdir()):
            raise FolderError(str(self.directory), "is not empty and holds no study.json (it "
                                                   "is not a study folder); choose another -o")
        else:
            self.variants.mkdir(parents=True, exist_ok=True)
            write_text(record, json.dumps(self._record(), indent=2) + "\n")
        self.variants.mkdir(parents=True, exist_ok=True)

    def _record(self) -> dict:
        s = self.study
        return {"study_hash": s.digest, "variants": len(s),
                "parameters": [p.name for p in s.parameters], "combine": s.combine,
                "study_file": s.source, "written_by": f"coordspace {__version__}"}

    def _check(self, record: Path) -> None:
        try:
            stored = json.loads(record.read_text(encoding="utf-8"))
            digest = stored["study_hash"]
        except (OSError, ValueError, KeyError, TypeError):
            raise FolderError(str(self.directory), f"its {STUDY_FILE} cannot be read; delete "
                                                   "the folder to start over") from None
        if digest != self.study.digest:
            raise FolderError(
                str(self.directory),
                f"holds the results of another study (study hash {str(digest)[:12]}…, this "
                f"study's {self.study.digest[:12]}…): the study file or its scenario changed "
                "since; use another output folder, or delete this one to start over")

    def _path(self, index: int) -> Path:
        return self.variants / f"{index:06d}.json"

    def finished(self) -> dict[int, dict]:
        """The rows already on disk, by variant index.

        Raises:
            FolderError: A row cannot be read, or its values are not its variant's.
        """
        rows = {}
        for path in sorted(self.variants.glob("[0-9]*.json")):
            try:
                row = json.loads(path.read_text(encoding="utf-8"))
                index = int(row["variant"])
            except (OSError, ValueError, KeyError, TypeError):
                raise FolderError(str(path), "is not a readable study row; delete it to "
                                             "compute that variant again") from None
            if not 0 <= index < len(self.study) or path.name != self._path(index).name:
                raise FolderError(str(path), "does not belong to this study")
            variant = self.study.variant(index)
            if not all(_same(row.get(name), value) for name, value in variant.values):
                raise FolderError(str(path), "holds other values than its variant; delete "
                                             "it to compute that variant again")
            rows[index] = row
        return rows

    def record(self, row: dict) -> None:
        """Write one finished row (atomically: a row is on disk whole or not at all)."""
        write_text(self._path(int(row["variant"])), json.dumps(row) + "\n")

    def write_tables(self, result: StudyResult) -> list[Path]:
        """``results.csv`` and ``results.parquet``, each whole or not at all."""
        import pyarrow.parquet as pq

        csv_path = write_text(self.directory / "results.csv", result.to_csv())
        parquet_path = self.directory / "results.parquet"
        with atomic_path(parquet_path) as tmp:
            pq.write_table(result.to_arrow(), tmp)
        return [csv_path, parquet_path]
