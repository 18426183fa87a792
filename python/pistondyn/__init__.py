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
    __version__,
)

__all__ = [
    "ContactError",
    "ConvergenceError",
    "FilmSolution",
    "FilmSolver",
    "PistondynError",
    "__version__",
]
