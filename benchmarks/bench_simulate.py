"""Whole-simulation benchmarks: settled orbit, one cycle, Table 2 sweeps, settled-orbit
cost against grid.

Usage: ``python benchmarks/bench_simulate.py`` (after ``make build``). Single-core figures
run with ``RAYON_NUM_THREADS=1`` in a child process; the sweep on all cores uses one process
per core. ``python benchmarks/bench_simulate.py sequencing [runs]``: the settled baseline
with and without grid sequencing (``settle_case(sequencing="auto" | "off")``) at 48×16,
72×24 and 144×48, the best of ``runs`` (default 3) each, with the figures' differences,
the load average and a pure-Python calibration loop (the machine is shared).
``python benchmarks/bench_simulate.py parallel``: ``pistondyn states`` on the baseline with
``--threads 1`` and ``--threads 2``, beside the machine's capacity (two busy processes at
once against one after the other), measured before and after the states runs.
``python benchmarks/bench_simulate.py cpu [runs]``: one cycle's CPU time of the calling
thread (the least of ``runs``, default 5; less sensitive to a shared machine's load than
the wall time) at 48×16 and 72×24, without and with the tangent, and per step.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from pistondyn import Case, simulate
from pistondyn.outcome import settle_case
from pistondyn.paper import table2
from pistondyn.simulate import CaseMap

TABLE2 = [row.changes() for row in table2()]


def run_case(changes: dict[str, float]) -> float:
    return simulate(Case().replace(changes)).summary.friction_power


def baseline(nt: int, nz: int) -> dict[str, float]:
    case = Case().replace({"numerics.n_theta": nt, "numerics.n_z": nz})
    simulate(case.replace({"numerics.n_theta": 8, "numerics.n_z": 4}))  # warm the import
    t0 = time.perf_counter()
    r = simulate(case)
    wall = time.perf_counter() - t0
    steps = r.cycles * case.numerics.steps_per_cycle
    return {
        "wall": wall,
        "cycles": r.cycles,
        "steps_per_s": steps / wall,
        "per_cycle": wall / r.cycles,
    }


def per_cycle(nt: int, nz: int, jacobian: bool = False) -> float:
    """One cycle from the thrust-side orbit (the best of three)."""
    cm = CaseMap(Case().replace({"numerics.n_theta": nt, "numerics.n_z": nz}))
    c = cm.case.piston.clearance
    start = (0.45 * c, 0.35 * c, 0.0, 0.0)
    cm(start, jacobian=jacobian)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        cm(start, jacobian=jacobian)
        best = min(best, time.perf_counter() - t0)
    return best


GRIDS = [(24, 8), (36, 12), (48, 16), (72, 24), (96, 32), (144, 48)]
SEQUENCED_GRIDS = [(48, 16), (72, 24), (144, 48)]


def calibration() -> float:
    """Seconds for a pure-Python loop of 10 million additions (the machine's speed now)."""
    t0 = time.perf_counter()
    total = 0
    for i in range(10_000_000):
        total += i
    return time.perf_counter() - t0


def sequencing(runs: int) -> dict[str, object]:
    """The settled baseline with and without sequencing on each grid, interleaved: the
    best of ``runs`` wall times each, the median ratio of the pairs, the requested grid's
    cycles and the figures' relative differences."""
    out: dict[str, object] = {}
    settle_case(Case().replace({"numerics.n_theta": 8, "numerics.n_z": 4}))  # warm the import
    for nt, nz in SEQUENCED_GRIDS:
        case = Case().replace({"numerics.n_theta": nt, "numerics.n_z": nz})
        row: dict[str, object] = {}
        results = {}
        # Interleaved, so that both see the same load; the best of each and the median of
        # the pairs' ratios (the machine is shared, its speed drifts between runs).
        walls: dict[str, list[float]] = {"auto": [], "off": []}
        for _ in range(runs):
            for mode in ("auto", "off"):
                t0 = time.perf_counter()
                r = settle_case(case, sequencing=mode)
                walls[mode].append(time.perf_counter() - t0)
                results[mode] = r
        for mode, r in results.items():
            row[mode] = {"wall": min(walls[mode]), "cycles": r.cycles, "converged": r.converged}
        row["pair_ratio"] = float(np.median(np.array(walls["off"]) / np.array(walls["auto"])))
        a, b = results["auto"], results["off"]
        assert a.start_state is not None and b.start_state is not None
        c = case.piston.clearance
        row["start_gap_over_c"] = (
            max(abs(x - y) for x, y in zip(a.start_state[:2], b.start_state[:2], strict=True)) / c
        )
        row["relative"] = {
            name: getattr(a.summary, name) / getattr(b.summary, name) - 1.0
            for name in ("friction_power", "oil_leakage", "min_film")
        }
        out[f"{nt}x{nz}"] = row
    return out


def child(task: str) -> None:
    out: dict[str, object]
    if task == "baseline":
        out = {f"{nt}x{nz}": baseline(nt, nz) for nt, nz in [(48, 16), (72, 24)]}
    elif task == "cycle":
        out = {
            f"{nt}x{nz}": {"plain": per_cycle(nt, nz), "tangent": per_cycle(nt, nz, True)}
            for nt, nz in [(48, 16), (72, 24)]
        }
    elif task.startswith("sequencing"):
        runs = int(task.split(":")[1]) if ":" in task else 3
        load = os.getloadavg()
        out = {"calibration_s": calibration(), "load_before": load[0], **sequencing(runs)}
        out["load_after"] = os.getloadavg()[0]
    elif task == "sweep":
        t0 = time.perf_counter()
        for changes in TABLE2:
            run_case(changes)
        out = {"wall": time.perf_counter() - t0}
    else:
        out = {f"{nt}x{nz}": baseline(nt, nz) for nt, nz in GRIDS}
    print(json.dumps(out))


def one_core(task: str) -> dict[str, object]:
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    res = subprocess.run(
        [sys.executable, __file__, "--child", task],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return dict(json.loads(res.stdout.strip().splitlines()[-1]))


def sweep_table2(jobs: int) -> float:
    """Table 2 through ``pistondyn.sweep`` with ``jobs`` worker processes, from a fresh
    interpreter: the wall time includes the workers' start-up (and the import)."""
    code = (
        "import time; t0 = time.perf_counter();"
        "import pistondyn;"
        "from pistondyn.paper import table2;"
        "rows = [r.changes() for r in table2()];"
        "vary = {k: [r[k] for r in rows] for k in rows[0]};"
        f"df = pistondyn.sweep(pistondyn.Case(), vary, zip=True, jobs={jobs});"
        "assert (df['status'] == 'ok').all(), df['status'];"
        "print(time.perf_counter() - t0)"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(res.stdout.strip().splitlines()[-1])


# One busy single-threaded process: the settled baseline on one core.
BUSY = "from pistondyn import Case, simulate; simulate(Case(), threads=1)"


def capacity() -> dict[str, float]:
    """Two busy processes one after the other against both at once (wall times, s): the
    machine's capacity for two (2.0 on two free cores)."""
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    cmd = [sys.executable, "-c", BUSY]
    t0 = time.perf_counter()
    for _ in range(2):
        subprocess.run(cmd, env=env, check=True)
    serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    procs = [subprocess.Popen(cmd, env=env) for _ in range(2)]
    for proc in procs:
        if proc.wait() != 0:
            raise RuntimeError("a busy process failed")
    together = time.perf_counter() - t0
    return {"serial": serial, "together": together, "capacity": serial / together}


def states(threads: int) -> float:
    """Wall time (s) of ``pistondyn states`` on the baseline with ``--threads threads``."""
    exe = os.path.join(os.path.dirname(sys.executable), "pistondyn")
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run(
            [exe, "states", "--threads", str(threads), "--quiet", "--out", out],
            check=True,
            capture_output=True,
        )
        return time.perf_counter() - t0


def cpu(runs: int) -> None:
    """One cycle's CPU time of this thread, the least of ``runs``, from the thrust-side orbit
    (one core: the band factorisation runs on the calling thread)."""
    for nt, nz in [(48, 16), (72, 24)]:
        cm = CaseMap(Case().replace({"numerics.n_theta": nt, "numerics.n_z": nz}))
        c = cm.case.piston.clearance
        start = (0.45 * c, 0.35 * c, 0.0, 0.0)
        steps = cm.case.numerics.steps_per_cycle
        for jacobian in (False, True):
            cm(start, jacobian=jacobian)
            best = float("inf")
            for _ in range(runs):
                t0 = time.thread_time()
                cm(start, jacobian=jacobian)
                best = min(best, time.thread_time() - t0)
            label = "with the tangent" if jacobian else "plain"
            print(
                f"  {nt}x{nz} {label}: {best * 1e3:.1f} ms a cycle, "
                f"{best / steps * 1e6:.1f} us a step"
            )


def parallel() -> None:
    print(f"load average {os.getloadavg()[0]:.2f}")
    cap = capacity()
    print(
        f"capacity: two busy processes one after the other {cap['serial']:.2f} s, at once "
        f"{cap['together']:.2f} s: {cap['capacity']:.2f}x"
    )
    one, two = states(1), states(2)
    print(f"pistondyn states: --threads 1 {one:.2f} s, --threads 2 {two:.2f} s: {one / two:.2f}x")
    cap = capacity()
    print(
        f"capacity again: {cap['serial']:.2f} s / {cap['together']:.2f} s: "
        f"{cap['capacity']:.2f}x; load average {os.getloadavg()[0]:.2f}"
    )


def main() -> None:
    if len(sys.argv) == 2 and sys.argv[1] == "parallel":
        parallel()
        return
    if len(sys.argv) >= 2 and sys.argv[1] == "cpu":
        cpu(int(sys.argv[2]) if len(sys.argv) > 2 else 5)
        return
    if len(sys.argv) == 3 and sys.argv[1] == "--child":
        child(sys.argv[2])
        return
    if len(sys.argv) >= 2 and sys.argv[1] == "sequencing":
        runs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
        got = one_core(f"sequencing:{runs}")
        print(
            f"calibration (10 million Python additions): {got.pop('calibration_s'):.2f} s; "
            f"load average {got.pop('load_before'):.2f} before, {got.pop('load_after'):.2f} after"
        )
        print(f"settled baseline, one core, best of {runs}: sequenced / unsequenced")
        for grid, row in got.items():
            assert isinstance(row, dict)
            a, b, rel = row["auto"], row["off"], row["relative"]
            print(
                f"  {grid}: {a['wall']:.3f} s ({a['cycles']} cycles) / {b['wall']:.3f} s "
                f"({b['cycles']} cycles), {b['wall'] / a['wall']:.2f}x (pairs' median "
                f"{row['pair_ratio']:.2f}x); start states "
                f"{row['start_gap_over_c']:.1e} C apart; power {rel['friction_power']:+.1e}, "
                f"leakage {rel['oil_leakage']:+.1e}, minimum film {rel['min_film']:+.1e}"
            )
        return
    print("baseline settled orbit, one core:")
    for grid, b in one_core("baseline").items():
        assert isinstance(b, dict)
        print(
            f"  {grid}: {b['wall']:.3f} s, {b['cycles']} cycles, {b['steps_per_s']:.0f} "
            f"steps/s, {b['per_cycle'] * 1e3:.1f} ms per cycle"
        )
    print("one cycle, 360 steps, one core (without / with the tangent):")
    for grid, t in one_core("cycle").items():
        assert isinstance(t, dict)
        print(f"  {grid}: {t['plain'] * 1e3:.1f} ms / {t['tangent'] * 1e3:.1f} ms")
    sweep1 = one_core("sweep")["wall"]
    print(f"Table 2 (8 cases, default grid), one process: {sweep1:.2f} s")
    for jobs in (1, 2):
        print(
            f"Table 2 through pistondyn.sweep(jobs={jobs}), fresh interpreter: "
            f"{sweep_table2(jobs):.2f} s"
        )
    nodes, times = [], []
    print("settled baseline against grid (one core):")
    for g, b in one_core("grid").items():
        assert isinstance(b, dict)
        nt, nz = (int(v) for v in g.split("x"))
        nodes.append(nt * nz)
        times.append(float(b["wall"]))
        print(f"  {g:>7}: {b['wall']:.3f} s, {b['cycles']} cycles")
    slope = np.polyfit(np.log(nodes), np.log(times), 1)[0]
    print(f"  fitted growth: time ∝ nodes^{slope:.2f}")


if __name__ == "__main__":
    main()
