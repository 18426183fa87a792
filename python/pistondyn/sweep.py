"""Design sweeps: a grid (or a zip) of cases run in parallel, resumable, failure-tolerant.

Each finished case is recorded the moment it finishes (``cases/<key>.json`` and, when it
succeeded, ``cases/<key>.npz`` under the output folder) and ``sweep.csv`` is rewritten from
the records; a rerun skips every case that has a record. ``<key>`` is a hash of the case's
TOML text, so the same case is recognised whatever the order of the sweep.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import multiprocessing
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pistondyn.case import Case, CaseError
from pistondyn.simulate import Result, simulate

if TYPE_CHECKING:
    import pandas as pd

Record = dict[str, Any]
Progress = Callable[[int, int, Record], None]
"""Called after each case: (finished so far, total, the case's record)."""

SUMMARY_COLUMNS = (
    "status",
    "friction_power_W",
    "oil_leakage_m3_s",
    "oil_leakage_cm3_h",
    "min_film_m",
    "min_film_um",
    "min_film_angle_deg",
    "max_eccentricity_ratio",
    "cycles",
    "converged",
    "stable",
    "error",
)


def expand(vary: Mapping[str, Sequence[Any]], zip_: bool = False) -> list[dict[str, Any]]:
    """The cases of a sweep as dotted-field changes: the full grid, or zipped lists."""
    keys = list(vary)
    values = [list(vary[k]) for k in keys]
    for k, v in zip(keys, values, strict=True):
        if not v:
            raise CaseError(k, v, "needs at least one value")
    if zip_:
        n = {len(v) for v in values}
        if len(n) != 1:
            raise CaseError(
                ",".join(keys), [len(v) for v in values], "zipped lists must have equal lengths"
            )
        combos: Iterable[tuple[Any, ...]] = zip(*values, strict=True)
    else:
        combos = itertools.product(*values)
    return [dict(zip(keys, c, strict=True)) for c in combos]


def case_key(case: Case) -> str:
    """A stable identifier of a case (hash of its TOML text)."""
    return hashlib.sha256(case.to_toml().encode()).hexdigest()[:16]


def _run(case: Case) -> tuple[str, Result | str]:
    """Worker: simulate, or report the failure; never raises for a physical failure."""
    import warnings

    from pistondyn.simulate import NotSettledWarning

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotSettledWarning)  # recorded as the status
            r = simulate(case)
        return ("ok" if r.converged else "not_settled"), r
    except Exception as err:  # recorded with its reason, the sweep goes on
        return "failed", f"{type(err).__name__}: {err}"


def _record(changes: Mapping[str, Any], status: str, outcome: Result | str) -> Record:
    rec: Record = {"values": dict(changes), "status": status}
    if isinstance(outcome, Result):
        s = outcome.summary
        rec.update(
            friction_power_W=s.friction_power,
            oil_leakage_m3_s=s.oil_leakage,
            oil_leakage_cm3_h=s.oil_leakage * 3.6e9,
            min_film_m=s.min_film,
            min_film_um=s.min_film * 1e6,
            min_film_angle_deg=math.degrees(s.min_film_angle),
            max_eccentricity_ratio=s.max_eccentricity_ratio,
            cycles=s.cycles,
            converged=outcome.converged,
            stable=outcome.stable,
            error="",
        )
    else:
        rec["error"] = outcome
    return rec


class _Store:
    def __init__(self, out: Path | None) -> None:
        self.dir = None if out is None else out / "cases"
        if self.dir is not None:
            self.dir.mkdir(parents=True, exist_ok=True)

    def get(self, key: str) -> Record | None:
        if self.dir is None:
            return None
        path = self.dir / f"{key}.json"
        try:
            rec: Record = json.loads(path.read_text())
        except (OSError, ValueError):
            return None  # missing or unreadable (e.g. cut short): run the case again
        return rec

    def put(self, key: str, rec: Record, result: Result | None) -> None:
        if self.dir is None:
            return
        if result is not None:
            tmp = self.dir / f"{key}.npz.tmp"
            result.save(tmp)
            tmp.replace(self.dir / f"{key}.npz")
        tmp = self.dir / f"{key}.json.tmp"
        tmp.write_text(json.dumps(rec, indent=1, sort_keys=True))
        tmp.replace(self.dir / f"{key}.json")

    def result(self, key: str) -> Result | None:
        if self.dir is None or not (self.dir / f"{key}.npz").exists():
            return None
        return Result.load(self.dir / f"{key}.npz")


def _frame(
    keys: Sequence[str], combos: Sequence[Mapping[str, Any]], records: Mapping[str, Record]
) -> pd.DataFrame:
    import pandas as pd

    rows = []
    for key, changes in zip(keys, combos, strict=True):
        rec = records.get(key)
        if rec is None:
            continue
        row: dict[str, Any] = dict(changes)
        row.update({c: rec.get(c, "") for c in SUMMARY_COLUMNS})
        row["key"] = key
        rows.append(row)
    columns = [*combos[0].keys(), *SUMMARY_COLUMNS, "key"] if combos else list(SUMMARY_COLUMNS)
    return pd.DataFrame(rows, columns=columns)


def sweep(
    case: Case,
    vary: Mapping[str, Sequence[Any]],
    *,
    jobs: int | None = None,
    client: Any = None,
    zip: bool = False,
    out: str | Path | None = None,
    progress: Progress | None = None,
) -> pd.DataFrame:
    """Run ``case`` with every combination of ``vary`` (dotted field → values).

    ``jobs`` local processes (default: all cores; 1 runs in this process), or the tasks go
    to a ``dask.distributed.Client`` when ``client`` is given. With ``out``, finished cases
    are recorded as they finish, ``sweep.csv`` is kept up to date, and a rerun skips what is
    recorded. Returns one row per finished case, in the order of the grid: the varied values,
    the summary (SI, plus cm³/h and µm), the status and, for a failure, its reason.
    """
    combos = expand(vary, zip)
    cases = [case.replace(c) for c in combos]  # validates every case before any work
    keys = [case_key(c) for c in cases]
    out_dir = None if out is None else Path(out)
    store = _Store(out_dir)
    records: dict[str, Record] = {}
    pending: list[int] = []
    for i, key in enumerate(keys):
        rec = store.get(key)
        if rec is not None:
            records[key] = rec
        elif key not in {keys[j] for j in pending}:
            pending.append(i)
    total = len(set(keys))

    def write_csv() -> None:
        if out_dir is not None:
            tmp = out_dir / "sweep.csv.tmp"
            _frame(keys, combos, records).to_csv(tmp, index=False)
            tmp.replace(out_dir / "sweep.csv")

    def finished(i: int, status: str, outcome: Result | str, keep: bool = True) -> None:
        rec = _record(combos[i], status, outcome)
        if keep:
            store.put(keys[i], rec, outcome if isinstance(outcome, Result) else None)
        records[keys[i]] = rec
        write_csv()
        if progress is not None:
            progress(len(records), total, rec)

    def collect(i: int, fut: Any) -> None:
        try:
            status, outcome = fut.result()
        except Exception as err:
            # The worker died (not the case's physics): report it, keep no record, so a
            # rerun tries the case again.
            finished(i, "failed", f"worker failed: {type(err).__name__}: {err}", keep=False)
            return
        finished(i, status, outcome)

    if client is not None:
        from distributed import as_completed

        futures = {client.submit(_run, cases[i], pure=False): i for i in pending}
        try:
            for fut in as_completed(list(futures)):  # type: ignore[no-untyped-call]
                collect(futures[fut], fut)
        finally:
            for fut in futures:
                fut.cancel()
    elif (jobs or os.cpu_count() or 1) <= 1 or len(pending) <= 1:
        for i in pending:
            status, outcome = _run(cases[i])
            finished(i, status, outcome)
    else:
        workers = min(jobs or os.cpu_count() or 1, len(pending))
        # Spawned, not forked: a fork would inherit the parent's rayon pool without its
        # threads and hang in the first parallel solve.
        pool = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn")
        )
        try:
            todo: dict[Future[tuple[str, Result | str]], int] = {
                pool.submit(_run, cases[i]): i for i in pending
            }
            while todo:
                done, _ = wait(todo, return_when=FIRST_COMPLETED)
                for fut in done:
                    collect(todo.pop(fut), fut)
        finally:
            pool.shutdown(wait=False, cancel_futures=True)
    write_csv()
    return _frame(keys, combos, records)


def load_results(out: str | Path, frame: pd.DataFrame) -> list[Result | None]:
    """The stored results of a sweep's rows (``None`` for failed cases)."""
    store = _Store(Path(out))
    return [store.result(str(k)) for k in frame["key"]]
