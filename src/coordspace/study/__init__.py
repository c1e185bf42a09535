"""Studies: many variants of one scenario, from a study file, on any executor, resumable.

``run_study(study, executor=None, directory=None)`` plans every variant through the
workflow and returns a :class:`StudyResult` (``to_pandas()``); ``open_executor`` gives the
serial, local-process or Dask engine.
"""

from coordspace.study.engines import EngineError, SerialExecutor, open_executor
from coordspace.study.fieldpath import (
    apply_value,
    check_field_path,
    field_path_text,
    parse_field_path,
)
from coordspace.study.result import StudyResult
from coordspace.study.run import StudyIncompleteError, run_study
from coordspace.study.runner import RESULT_COLUMNS, STATUSES
from coordspace.study.spec import (
    MAX_VARIANTS,
    Parameter,
    Study,
    Variant,
    load_study,
    study_from_dict,
)

__all__ = [
    "MAX_VARIANTS",
    "RESULT_COLUMNS",
    "STATUSES",
    "EngineError",
    "Parameter",
    "SerialExecutor",
    "Study",
    "StudyIncompleteError",
    "StudyResult",
    "Variant",
    "apply_value",
    "check_field_path",
    "field_path_text",
    "load_study",
    "open_executor",
    "parse_field_path",
    "run_study",
    "study_from_dict",
]
