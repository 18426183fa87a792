"""pistondyn: secondary dynamics of the ringless piston of a reciprocating compressor.

The film kernel is written in Rust (``pistondyn._core``); this package is its Python face.
All quantities are SI: metres, seconds, pascals (absolute), newtons.
"""

from pistondyn._core import (
    ContactError,
    ConvergenceError,
    FilmSolution,
    FilmSolver,
    PistondynError,
    Stepper,
    __version__,
)
from pistondyn.case import Case, CaseError
from pistondyn.simulate import NotSettledWarning, Result, Summary, simulate
from pistondyn.sweep import sweep  # the function; the module stays importable by name

__all__ = [
    "Case",
    "CaseError",
    "ContactError",
    "ConvergenceError",
    "FilmSolution",
    "FilmSolver",
    "NotSettledWarning",
    "PistondynError",
    "Result",
    "Stepper",
    "Summary",
    "__version__",
    "simulate",
    "sweep",
]
