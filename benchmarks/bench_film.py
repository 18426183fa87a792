"""Wall time of one film solve from Python (the bindings' overhead included).

Usage: ``python benchmarks/bench_film.py`` (after ``make build``). Prints one line per grid,
solver and cavitation model: the median of repeated solves in microseconds.
"""

from __future__ import annotations

import statistics
import time

from pistondyn import FilmSolver


def inputs() -> dict[str, float]:
    c = 4e-6
    return {
        "radius": 11.5e-3,
        "clearance": c,
        "viscosity": 5e-3,
        "piston_length": 22e-3,
        "band_end": 20.8e-3,
        "pin_z": 11e-3,
        "e_top": 0.3 * c,
        "e_bottom": -0.2 * c,
        "de_top": 1e-5,
        "de_bottom": -1e-5,
        "sliding_speed": -2.83,
        "p_top": 600e3,
        "p_bottom": 114.8e3,
    }


def median_us(solver: FilmSolver, repeats: int) -> tuple[float, int]:
    case = inputs()
    solver.solve(**case)
    times = []
    its = 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        its = solver.solve(**case).iterations
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6, its


def main() -> None:
    print(f"{'grid':>8} {'solver':>7} {'cavitation':>10} {'median µs':>10} {'iterations':>10}")
    for nt, nz in [(72, 24), (144, 48)]:
        for solver in ["direct", "banded", "sor"]:
            for cav in ["none", "gumbel", "reynolds"]:
                repeats = 5 if solver == "sor" else 200
                fs = FilmSolver(nt, nz, cav, solver=solver)  # type: ignore[arg-type]
                us, its = median_us(fs, repeats)
                print(f"{nt:>4}x{nz:<3} {solver:>7} {cav:>10} {us:10.1f} {its:10d}")


if __name__ == "__main__":
    main()
