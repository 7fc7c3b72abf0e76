"""The checker: names, types, reactions, requirements and partitions, each a pass returning
diagnostics."""

from __future__ import annotations

from .. import ast as A
from ..diagnostics import Diagnostics
from .model import Model
from .names import check_names
from .partition import check_partitions
from .reactions import check_reactions
from .requirements import check_requirement_names, check_requirements, type_requirements
from .types import check_types


REALS = ("double", "float")  # the arithmetic a proof is about: the C's real type


def _names(model: Model, diags: Diagnostics) -> None:
    check_names(model, diags)
    check_requirement_names(model, diags)


def _types(model: Model, diags: Diagnostics) -> None:
    check_types(model, diags)
    if not diags.has_errors:
        type_requirements(model, diags)


def run_passes(spec: A.Spec, diags: Diagnostics, real: str = "double") -> Model:
    """Run the passes in order, stopping after the first one that found errors. The model
    holds what the passes that ran learnt, errors or not (an editor shows it). `real` is
    the arithmetic the partitions are proven in: IEEE double, or single (--real float)."""
    assert real in REALS, real
    model = Model(spec, real=real)
    for phase in (_names, _types, check_reactions, check_requirements, check_partitions):
        phase(model, diags)
        if diags.has_errors:
            break
    return model


def check(spec: A.Spec, diags: Diagnostics, real: str = "double") -> Model | None:
    """The checked model, or None when the spec has errors."""
    model = run_passes(spec, diags, real)
    return None if diags.has_errors else model
