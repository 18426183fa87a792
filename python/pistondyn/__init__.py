"""pistondyn: secondary dynamics of the ringless piston of a reciprocating compressor.

The film kernel is written in Rust (``pistondyn._core``); this package is its Python face.
All quantities are SI: metres, seconds, pascals (absolute), newtons. Every error pistondyn
raises is a :class:`PistondynError`, every warning a :class:`PistondynWarning`
(:mod:`pistondyn.errors`).
"""

from importlib.metadata import PackageNotFoundError, version

from pistondyn._core import FilmSolution, FilmSolver, Stepper
from pistondyn.case import Case
from pistondyn.errors import (
    CaseError,
    CaseFileError,
    ContactError,
    ConvergenceError,
    GridDependenceWarning,
    NotSettledWarning,
    NumericalError,
    PistondynError,
    PistondynWarning,
    PlausibilityWarning,
    RecordWarning,
    ResultFileError,
    StepRangeError,
    UsageError,
    WorkerStartError,
)
from pistondyn.optimize import optimize
from pistondyn.result import Result, Summary
from pistondyn.simulate import simulate
from pistondyn.stability import stability_map
from pistondyn.states import settled_states
from pistondyn.sweep import sweep  # the function; the module stays importable by name

try:
    # One source: the package metadata, which maturin takes from Cargo.toml.
    __version__ = version("pistondyn")
except PackageNotFoundError:  # pragma: no cover - the extension is always installed
    from pistondyn._core import __version__

__all__ = [
    "Case",
    "CaseError",
    "CaseFileError",
    "ContactError",
    "ConvergenceError",
    "FilmSolution",
    "FilmSolver",
    "GridDependenceWarning",
    "NotSettledWarning",
    "NumericalError",
    "PistondynError",
    "PistondynWarning",
    "PlausibilityWarning",
    "RecordWarning",
    "Result",
    "ResultFileError",
    "StepRangeError",
    "Stepper",
    "Summary",
    "UsageError",
    "WorkerStartError",
    "__version__",
    "optimize",
    "settled_states",
    "simulate",
    "stability_map",
    "sweep",
]
