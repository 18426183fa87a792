"""Design sweeps: a grid (or a zip) of cases run in parallel, resumable, failure-tolerant.

Each finished case is recorded the moment it finishes (``cases/<key>.json`` and, when it
produced a cycle, ``cases/<key>.npz`` under the output folder) and ``sweep.csv`` is
rewritten from the records; a rerun skips every case that has a record. ``<key>`` is a
hash of the case's TOML text, so the same case is recognised whatever the order of the
sweep. Each record carries its case (the JSON record its key and TOML text, the result
file its case) and is checked against its key when read back. A record that cannot be read
back whole (cut short, corrupt, not a record) or that is another case's (files swapped or
copied under the wrong name) is moved aside to ``<name>.bad`` with a :class:`RecordWarning`
and its case runs again.

Two sweeps may share one output folder at the same time (the same command started twice,
say): both complete. Every file is written under a temporary name of its own writer and
renamed into place (atomic), so a reader sees a whole file or none; before a case starts,
a record another sweep has written meanwhile is taken instead of running the case again;
a case both start at once is computed twice, which is harmless (the same record). No lock
is taken, and ``sweep.csv`` holds the rows of the sweep that wrote it last.

Local worker processes are *spawned* (a forked child would inherit the parent's rayon
thread pool without its threads and hang in its first parallel solve): each imports the
main module of the program first, so a script calling :func:`sweep` with ``jobs > 1``
must do so under ``if __name__ == "__main__":``. Workers ignore Ctrl-C (the parent
decides) and exit when the parent dies, even by ``kill -9``.

Local processes are handed one case each at a time (no case waits in a queue), so on
Ctrl-C (SIGINT) the parent hands out no more cases, waits for the running ones (at most
``jobs``) and records them, writes ``sweep.csv`` and raises ``KeyboardInterrupt``; a
second Ctrl-C stops the running cases too.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import multiprocessing
import os
import signal
import sys
import threading
import uuid
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any

from pistondyn import units
from pistondyn.case import Case
from pistondyn.errors import (
    CaseError,
    NotSettledWarning,
    PlausibilityWarning,
    RecordWarning,
    WorkerStartError,
)
from pistondyn.result import Result
from pistondyn.simulate import simulate

if TYPE_CHECKING:
    import pandas as pd

Record = dict[str, Any]
Progress = Callable[[int, int, Record], None]
"""Called after each case: (finished so far, total, the case's record)."""

STATUSES = ("ok", "not_settled", "drifting", "grid_dependent", "failed")

DRIFT_COLUMNS = ("drift_crown_m_per_cycle", "drift_skirt_m_per_cycle")
"""When a case did not settle (or failed while drifting): the last cycle's change of the
crown's and the skirt bottom's lateral position (m per cycle, ``+x`` the thrust side)."""

SUMMARY_COLUMNS = (
    "status",
    *units.summary_keys(),
    "cycles",
    "converged",
    "stable",
    "multistable",
    "mu_max",
    *DRIFT_COLUMNS,
    "contact",
    "plausibility",
    "error",
)
"""The columns of a sweep's rows after the varied fields (then ``key``). ``mu_max`` is
:attr:`Result.mu_max` (``|μ|max`` of the cycle map's multipliers; empty where the orbit did
not settle or the case failed), so a stability study need not read each stored result."""


def _check_vary(vary: Mapping[str, Any]) -> dict[str, list[Any]]:
    if not isinstance(vary, Mapping) or not vary:
        raise CaseError("vary", vary, "must be a non-empty mapping: dotted field → list of values")
    out: dict[str, list[Any]] = {}
    for k, v in vary.items():
        if isinstance(v, str | bytes | Mapping) or not isinstance(v, Iterable):
            raise CaseError(
                str(k),
                v,
                "must be a list of values (one value is a list of one, e.g. ['gumbel'])",
            )
        out[str(k)] = list(v)
        if not out[str(k)]:
            raise CaseError(str(k), out[str(k)], "needs at least one value")
    return out


def expand(vary: Mapping[str, Sequence[Any]], zip_: bool = False) -> list[dict[str, Any]]:
    """The cases of a sweep as dotted-field changes: the full grid, or zipped lists."""
    lists = _check_vary(vary)
    keys = list(lists)
    values = [lists[k] for k in keys]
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


class Failure(str):
    """A failed case's reason, with the drift the orbit was on when it failed (if known)."""

    drift: tuple[float, float] | None = None


def _failure(err: Exception) -> Failure:
    out = Failure(f"{type(err).__name__}: {err}")
    drift = getattr(err, "drift", None)
    if drift is not None:
        out.drift = (float(drift.per_cycle[0]), float(drift.per_cycle[1]))
    return out


def _run(case: Case) -> tuple[str, Result | str]:
    """Simulate, or report the failure; never raises for a physical failure."""
    try:
        with warnings.catch_warnings():
            # Recorded in the row (status, plausibility) instead.
            warnings.simplefilter("ignore", NotSettledWarning)
            warnings.simplefilter("ignore", PlausibilityWarning)
            r = simulate(case)
        return r.status, r
    except Exception as err:  # recorded with its reason, the sweep goes on
        return "failed", _failure(err)


def _ping() -> int:
    """A worker's first task: proves that the workers can start."""
    return os.getpid()


def _watch_parent(parent: int) -> None:
    import time

    while True:
        time.sleep(1.0)
        if os.getppid() != parent:
            os._exit(1)


def _worker_init(parent: int) -> None:
    """Worker start-up: ignore Ctrl-C (the parent handles it) and die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            pr_set_pdeathsig = 1
            ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGTERM), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the death signal was armed
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _key_of_toml(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def case_key(case: Case) -> str:
    """A stable identifier of a case (hash of its TOML text)."""
    return _key_of_toml(case.to_toml())


def _write_atomic(path: Path, write: Callable[[Path], object]) -> None:
    """Write ``path`` through a temporary file of this writer alone, renamed into place: a
    reader, or another writer of the same path, never sees a partial file."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}-{uuid.uuid4().hex[:12]}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def _record(case: Case, changes: Mapping[str, Any], status: str, outcome: Result | str) -> Record:
    toml = case.to_toml()
    rec: Record = {"values": dict(changes), "status": status, "key": _key_of_toml(toml)}
    rec["case"] = toml  # the record carries its case: checked against its key when read
    drift = outcome.drift if isinstance(outcome, Result | Failure) else None
    rec.update(zip(DRIFT_COLUMNS, drift or (None, None), strict=True))
    if isinstance(outcome, Result):
        s = outcome.summary
        rec.update(units.summary_values(s))
        rec.update(
            cycles=s.cycles,
            converged=outcome.converged,
            stable=outcome.stable,
            # Empty unless the case asks for the check (numerics.check_multistability).
            multistable="" if s.multistable is None else s.multistable,
            mu_max=outcome.mu_max,  # nan (JSON null) where it did not settle
            contact=s.contact_text() if s.contact_ranges else "",
            plausibility="; ".join(s.plausibility),
            error=outcome.message if outcome.status in ("drifting", "grid_dependent") else "",
        )
    else:
        rec["error"] = str(outcome)
    return rec


def _valid(rec: Any, key: str) -> str:
    """Why ``rec`` is not the whole record of case ``key`` ('' when it is)."""
    if not isinstance(rec, dict):
        return f"not a record but {type(rec).__name__}"
    if not isinstance(rec.get("case"), str) or not isinstance(rec.get("key"), str):
        return "it does not carry its case (key and TOML text)"
    if rec["key"] != key or _key_of_toml(rec["case"]) != key:
        return f"it is the record of case {rec['key']}, not of {key}"
    if rec.get("status") not in STATUSES:
        return f"status {rec.get('status')!r} is not one of {', '.join(STATUSES)}"
    if not isinstance(rec.get("values"), dict):
        return "no varied values"
    if rec["status"] == "failed":
        if not isinstance(rec.get("error"), str):
            return "a failure without its reason"
        return ""
    for q in units.SUMMARY:
        for c in {q.si_key, q.key}:
            v = rec.get(c)
            if not (isinstance(v, int | float) or (q.optional and v is None and c in rec)):
                return f"no {c}"
    # Absent from a record of an older pistondyn, which also lacks a figure above.
    mu = rec.get("mu_max", "")
    if not (mu is None or (isinstance(mu, int | float) and not isinstance(mu, bool))):
        return "no mu_max"
    return ""


class _Store:
    def __init__(self, out: Path | None) -> None:
        self.dir = None if out is None else out / "cases"
        if self.dir is not None:
            self.dir.mkdir(parents=True, exist_ok=True)

    def _discard(self, key: str, why: str) -> None:
        assert self.dir is not None
        moved = []
        for suffix in (".json", ".npz"):
            path = self.dir / f"{key}{suffix}"
            bad = path.with_name(path.name + ".bad")
            try:
                path.replace(bad)
            except FileNotFoundError:  # none, or another sweep moved it aside first
                continue
            moved.append(bad.name)
        warnings.warn(
            f"sweep record {self.dir / key}.json unreadable ({why}); moved aside to "
            f"{', '.join(moved) or 'nothing (already moved)'}; the case runs again",
            RecordWarning,
            stacklevel=4,
        )

    def get(self, key: str) -> Record | None:
        """The case's record, if it has a whole one (a bad one is moved aside)."""
        if self.dir is None:
            return None
        path = self.dir / f"{key}.json"
        try:
            rec: Any = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as err:
            self._discard(key, f"{type(err).__name__}: {err}")
            return None
        why = _valid(rec, key)
        if not why and rec["status"] != "failed":
            try:
                other = case_key(Result.load(self.dir / f"{key}.npz").case)
            except (OSError, ValueError) as err:
                why = f"its result {key}.npz: {type(err).__name__}: {err}"
            else:
                if other != key:
                    why = f"its result {key}.npz is that of case {other}"
        if why:
            self._discard(key, why)
            return None
        return dict(rec)

    def put(self, key: str, rec: Record, result: Result | None) -> None:
        if self.dir is None:
            return
        if result is not None:  # first the result, so that a whole record has one
            _write_atomic(self.dir / f"{key}.npz", result.save)
        text = json.dumps(units.json_safe(rec), indent=1, sort_keys=True, allow_nan=False)
        _write_atomic(self.dir / f"{key}.json", lambda p: p.write_text(text, encoding="utf-8"))

    def result(self, key: str) -> Result | None:
        """The case's stored result (``None``: none, unreadable, or another case's)."""
        if self.dir is None:
            return None
        try:
            r = Result.load(self.dir / f"{key}.npz")
        except (OSError, ValueError):
            return None
        return r if case_key(r.case) == key else None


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


@contextlib.contextmanager
def _deferred_interrupts() -> Iterator[threading.Event]:
    """While active, a first Ctrl-C only sets the event; a second raises as usual."""
    flag = threading.Event()
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield flag
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        if flag.is_set():
            raise KeyboardInterrupt
        flag.set()

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)


WORKER_START_HELP = (
    "the sweep's worker processes could not start. Workers are spawned: each first "
    "imports the program's main module, so a script that calls pistondyn.sweep() with "
    'jobs > 1 must do so under `if __name__ == "__main__":` (else every worker runs the '
    "script again); jobs=1 runs the cases in this process"
)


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
    """Run ``case`` with every combination of ``vary`` (dotted field → list of values).

    ``jobs`` local processes (default: all cores; 1 runs in this process), or the tasks go
    to a ``dask.distributed.Client`` when ``client`` is given. With ``out``, finished cases
    are recorded as they finish, ``sweep.csv`` is kept up to date, and a rerun skips what is
    recorded. Two sweeps on one ``out`` at the same time both complete (see the module's
    notes): a case the other has recorded is taken from its record, none is lost. On
    Ctrl-C only the running cases (at most ``jobs``) finish; the queued ones never start.
    Returns one row per finished case, in the order of the grid: the varied values,
    the summary (SI, plus cm³/h and µm), the status, why the state is physically doubtful
    (``plausibility``) and, for a failure, its reason. Raises :class:`CaseError` for a bad
    ``vary``, ``jobs`` or case, :class:`WorkerStartError` when worker processes cannot start.
    """
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise CaseError("jobs", jobs, "must be an integer >= 1 (or None: all cores)")
    combos = expand(vary, zip)
    cases = [case.replace(c) for c in combos]  # validates every case before any work
    keys = [case_key(c) for c in cases]
    if out is not None and (not isinstance(out, str | os.PathLike) or str(out) == ""):
        raise CaseError("out", out, "must be a folder path (str or os.PathLike), or None")
    out_dir = None if out is None else Path(out)
    store = _Store(out_dir)
    records: dict[str, Record] = {}
    pending: list[int] = []
    seen: set[str] = set()
    for i, key in enumerate(keys):
        if key in seen:
            continue
        seen.add(key)
        rec = store.get(key)
        if rec is not None:
            records[key] = rec
        else:
            pending.append(i)
    total = len(seen)

    def write_csv() -> None:
        if out_dir is not None:
            frame = _frame(keys, combos, records)
            _write_atomic(out_dir / "sweep.csv", lambda p: frame.to_csv(p, index=False))

    def finished(i: int, status: str, outcome: Result | str, keep: bool = True) -> None:
        rec = _record(cases[i], combos[i], status, outcome)
        if keep:
            store.put(keys[i], rec, outcome if isinstance(outcome, Result) else None)
        report(i, rec)

    def report(i: int, rec: Record) -> None:
        records[keys[i]] = rec
        write_csv()
        if rec.get("plausibility"):
            vals = ", ".join(f"{k}={v}" for k, v in combos[i].items())
            warnings.warn(f"{vals}: {rec['plausibility']}", PlausibilityWarning, stacklevel=3)
        if progress is not None:
            progress(len(records), total, rec)

    def recorded_meanwhile(i: int) -> bool:
        """Whether another sweep on ``out`` has recorded case ``i`` since this one looked
        (then its record is this sweep's)."""
        rec = store.get(keys[i])
        if rec is not None:
            report(i, rec)
        return rec is not None

    workers = 1 if jobs == 1 else min(jobs or os.cpu_count() or 1, max(len(pending), 1))
    try:
        if client is not None:
            _on_dask(client, cases, pending, finished)
        elif workers <= 1 or len(pending) <= 1:
            for i in pending:
                if not recorded_meanwhile(i):
                    status, outcome = _run(cases[i])
                    finished(i, status, outcome)
        else:
            _on_processes(workers, cases, pending, finished, recorded_meanwhile)
    finally:
        write_csv()
    return _frame(keys, combos, records)


Finished = Callable[..., None]


def _on_dask(
    client: Any, cases: Sequence[Case], pending: Sequence[int], finished: Finished
) -> None:
    from distributed import as_completed

    futures = {client.submit(_run, cases[i], pure=False): i for i in pending}
    collected: set[Any] = set()

    def collect(fut: Any) -> None:
        collected.add(fut)
        i = futures[fut]
        try:
            status, outcome = fut.result()
        except Exception as err:
            finished(i, "failed", f"worker failed: {type(err).__name__}: {err}", keep=False)
            return
        finished(i, status, outcome)

    try:
        for fut in as_completed(list(futures)):  # type: ignore[no-untyped-call]
            collect(fut)
    except KeyboardInterrupt:
        for fut in futures:
            if fut not in collected and fut.status == "finished":
                collect(fut)
        raise
    finally:
        for fut in futures:
            fut.cancel()


def _on_processes(
    workers: int,
    cases: Sequence[Case],
    pending: Sequence[int],
    finished: Finished,
    recorded_meanwhile: Callable[[int], bool],
) -> None:
    """Run the ``pending`` cases on ``workers`` spawned processes, handing out a case only
    when a worker is free: the executor moves submitted tasks into its call queue ahead of
    the workers, where they can no longer be cancelled, so submitting every case at once
    would run a queued case after Ctrl-C."""
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_worker_init,
        initargs=(os.getpid(),),
    )
    abandon = True
    try:
        with _deferred_interrupts() as interrupted:
            ping = pool.submit(_ping)
            queued = list(reversed(pending))  # popped from the end: in the grid's order
            todo: dict[Future[tuple[str, Result | str]], int] = {}

            def hand_out() -> None:
                while queued and len(todo) < workers:
                    i = queued.pop()
                    if recorded_meanwhile(i):
                        continue
                    try:
                        todo[pool.submit(_run, cases[i])] = i
                    except BrokenProcessPool as err:  # as in the loop below
                        if not ping.done() or ping.exception() is not None:
                            raise WorkerStartError(WORKER_START_HELP) from err
                        finished(i, "failed", f"worker failed: {type(err).__name__}: {err}", False)

            hand_out()
            draining = False
            while todo:
                try:
                    done, _ = wait(todo, timeout=0.25, return_when=FIRST_COMPLETED)
                except KeyboardInterrupt:
                    if draining:
                        raise
                    interrupted.set()
                    done = set()
                finished_now = [(fut, todo.pop(fut)) for fut in done]
                if not interrupted.is_set():
                    hand_out()  # the free workers start before the records are written
                for fut, i in finished_now:
                    try:
                        status, outcome = fut.result()
                    except BrokenProcessPool as err:
                        if interrupted.is_set():
                            # Ctrl-C reached workers still starting (before they ignore it).
                            raise KeyboardInterrupt from err
                        if not ping.done() or ping.exception() is not None:
                            raise WorkerStartError(WORKER_START_HELP) from err
                        # A worker died (not the case's physics): no record, so that a
                        # rerun tries the case again.
                        finished(i, "failed", f"worker failed: {type(err).__name__}: {err}", False)
                        continue
                    except Exception as err:
                        finished(i, "failed", f"worker failed: {type(err).__name__}: {err}", False)
                        continue
                    finished(i, status, outcome)
                if interrupted.is_set() and not draining:
                    draining = True
                    for fut in list(todo):
                        if fut.cancel():  # not yet taken by a worker
                            queued.append(todo.pop(fut))
                    if todo:
                        print(
                            f"pistondyn: interrupted; finishing the {len(todo)} running "
                            f"case(s), {len(queued)} not started (Ctrl-C again to stop them)",
                            file=sys.stderr,
                        )
            abandon = False
            if interrupted.is_set():
                raise KeyboardInterrupt
    finally:
        if abandon:
            # Interrupted twice, or failed: stop the workers' running cases now.
            for proc in list(getattr(pool, "_processes", {}).values()):
                with contextlib.suppress(Exception):
                    proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)


def load_results(out: str | Path, frame: pd.DataFrame) -> list[Result | None]:
    """The stored results of a sweep's rows (``None`` for failed or unreadable cases)."""
    store = _Store(Path(out))
    return [store.result(str(k)) for k in frame["key"]]
