"""Studies: many variants of one scenario, from a study file."""

from coordspace.study.fieldpath import (
    apply_value,
    check_field_path,
    field_path_text,
    parse_field_path,
)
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
    "Parameter",
    "Study",
    "Variant",
    "apply_value",
    "check_field_path",
    "field_path_text",
    "load_study",
    "parse_field_path",
    "study_from_dict",
]
