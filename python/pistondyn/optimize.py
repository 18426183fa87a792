"""Design optimisation over a box of case fields: the best design, or the Pareto front.

The study is optuna's (Akiba et al., KDD 2019): its tree-structured Parzen estimator samples
the box for one or several objectives at once and takes constraints into account
(``constraints_func``), and its journal file makes a study resumable — rerun the same
command and it goes on where it stopped. optuna is chosen over ``scipy.optimize`` because
the objectives here are noisy at the level of the settling tolerance, may fail (a case that
reaches the wall, one that does not settle) and come in pairs (power against leakage); a
gradient method would need smooth, always-defined objectives.

Trials run in batches through :func:`pistondyn.sweep.sweep`, so they use the same local
processes or Dask cluster, record each case as it finishes and never recompute one. A case
that fails (wall contact without the contact model, no settled state) is recorded as
infeasible with its reason and told to the study as failed; the study goes on.

Objectives are summary figures (``pistondyn.units.SUMMARY`` names, SI): ``"friction_power"``
is minimised, ``"max:min_film"`` maximised. Constraints read ``"min_film >= 1.5e-6"`` (SI).
Besides the summary figures, :data:`DERIVED` names figures of the settled orbit that are not
in the summary: ``stability_margin``, ``1 − |μ|max`` of the cycle map's multipliers
(:func:`pistondyn.stability.stability_margin`; ``"max:stability_margin"`` designs for a
stiffly held orbit, ``"stability_margin >= 0.05"`` asks that a disturbance shrink by at least
5 % per cycle). A trial whose orbit did not settle has no margin: it is infeasible, as for
every objective.
"""

from __future__ import annotations

import math
import operator
import re
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from pistondyn import units
from pistondyn.case import Case
from pistondyn.errors import CaseError

if TYPE_CHECKING:
    import optuna
    import pandas as pd
    from matplotlib.figure import Figure

    from pistondyn.result import Result

Direction = Literal["minimize", "maximize"]

_OPS: dict[str, Callable[[float, float], bool]] = {
    ">=": operator.ge,
    "<=": operator.le,
    ">": operator.gt,
    "<": operator.lt,
}


DERIVED: dict[str, units.Quantity] = {
    "stability_margin": units.Quantity(
        name="stability_margin",
        label="stability margin 1 − |μ|max",
        si_unit="-",
        unit="-",
        factor=1.0,
        si_key="stability_margin",
        key="stability_margin",
        digits=4,
    ),
}
"""Figures an objective or constraint may name besides the summary's, each computed from
the trial's settled :class:`~pistondyn.result.Result` (:func:`_derived`): the stability
margin ``1 − |μ|max`` (dimensionless)."""


def _quantity(name: str, what: str) -> units.Quantity:
    for q in units.SUMMARY:
        if q.name == name:
            return q
    if name in DERIVED:
        return DERIVED[name]
    names = ", ".join([*(q.name for q in units.SUMMARY), *DERIVED])
    raise CaseError(what, name, f"must be a summary figure, one of {names}")


def _derived(name: str, result: Result) -> float:
    """The :data:`DERIVED` figure ``name`` of a trial's result (nan: not settled)."""
    from pistondyn.stability import stability_margin

    assert name == "stability_margin", name
    return stability_margin(result)


@dataclass(frozen=True)
class Objective:
    """A summary figure to minimise or maximise."""

    name: str
    direction: Direction = "minimize"

    @classmethod
    def parse(cls, text: str) -> Objective:
        """``"friction_power"`` (minimised) or ``"max:min_film"`` / ``"min:oil_leakage"``."""
        head, sep, tail = text.strip().partition(":")
        if sep and head in ("max", "min"):
            direction: Direction = "maximize" if head == "max" else "minimize"
            name = tail.strip()
        else:
            direction, name = "minimize", text.strip()
        _quantity(name, "objective")
        return cls(name, direction)

    @property
    def column(self) -> str:
        """The sweep column of its SI value."""
        return _quantity(self.name, "objective").si_key


@dataclass(frozen=True)
class Constraint:
    """``name op bound`` on a summary figure (SI), e.g. ``min_film >= 1.5e-6``."""

    name: str
    op: str
    bound: float

    @classmethod
    def parse(cls, text: str) -> Constraint:
        m = re.fullmatch(r"\s*([a-z_]+)\s*(>=|<=|>|<)\s*([-+0-9.eE]+)\s*", text)
        if m is None:
            raise CaseError(
                "constraint", text, "must read NAME OP VALUE, e.g. 'min_film >= 1.5e-6' (SI)"
            )
        name, op, value = m.groups()
        _quantity(name, "constraint")
        try:
            bound = float(value)
        except ValueError:
            raise CaseError("constraint", text, f"{value!r} is not a number") from None
        if not math.isfinite(bound):
            raise CaseError("constraint", text, "the bound must be finite")
        return cls(name, op, bound)

    @property
    def column(self) -> str:
        return _quantity(self.name, "constraint").si_key

    def violation(self, value: float) -> float:
        """≤ 0 when satisfied (optuna's convention), the shortfall otherwise."""
        if self.op in (">=", ">"):
            return self.bound - value
        return value - self.bound

    def holds(self, value: float) -> bool:
        return _OPS[self.op](value, self.bound)

    def __str__(self) -> str:
        return f"{self.name} {self.op} {self.bound:g}"


@dataclass(frozen=True)
class Range:
    """A varied field's interval; ``log`` samples it on a log scale."""

    low: float
    high: float
    log: bool = False

    @classmethod
    def parse(cls, field_name: str, text: str) -> Range:
        """``"2e-6:6e-6"`` or ``"1e-3:1e-2:log"``."""
        parts = text.split(":")
        try:
            lo, hi = float(parts[0]), float(parts[1])
        except (IndexError, ValueError):
            raise CaseError(field_name, text, "must read LOW:HIGH[:log], e.g. 2e-6:6e-6") from None
        log = len(parts) == 3 and parts[2] == "log"
        if len(parts) > 3 or (len(parts) == 3 and not log):
            raise CaseError(field_name, text, "must read LOW:HIGH[:log]")
        return cls.checked(field_name, lo, hi, log)

    @classmethod
    def checked(cls, field_name: str, lo: float, hi: float, log: bool = False) -> Range:
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise CaseError(field_name, (lo, hi), "needs finite LOW < HIGH")
        if log and lo <= 0.0:
            raise CaseError(field_name, (lo, hi), "a log range needs LOW > 0")
        return cls(lo, hi, log)


@dataclass
class OptimizeResult:
    """What a study found. SI units."""

    trials: pd.DataFrame
    """One row per trial: number, the varied values, the objectives, the constraints'
    values and violations, ``feasible``, ``status`` and, for a failure, its ``error``."""
    objectives: tuple[Objective, ...]
    constraints: tuple[Constraint, ...]
    best: dict[str, Any] | None
    """One objective: the best feasible trial's row (``None`` if none is feasible)."""
    best_case: Case | None
    """The case of :attr:`best`."""
    pareto: pd.DataFrame | None
    """Several objectives: the feasible trials no other feasible trial dominates."""
    study: optuna.Study = field(repr=False)


def _sampler(seed: int, n: int) -> optuna.samplers.BaseSampler:
    import optuna

    # Constraints reach the sampler through each trial's `set_constraint`.
    return optuna.samplers.TPESampler(
        seed=seed, multivariate=True, n_startup_trials=max(4, min(10, n // 4))
    )


def optimize(
    case: Case,
    vary: Mapping[str, Range | tuple[float, float]],
    *,
    objectives: Sequence[str | Objective] = ("friction_power",),
    constraints: Sequence[str | Constraint] = (),
    trials: int = 40,
    jobs: int | None = 1,
    client: Any = None,
    out: str | Path | None = None,
    seed: int = 0,
    progress: Callable[[int, int, dict[str, Any]], None] | None = None,
) -> OptimizeResult:
    """Search the box ``vary`` (dotted field → ``Range`` or ``(low, high)``, SI) of ``case``.

    ``trials`` cases are simulated in batches of ``jobs`` (local processes; ``client``: a
    ``dask.distributed.Client``). With ``out`` the study is resumable (``study.log``), each
    case is recorded (``cases/``) and the tables and figures are written there
    (``trials.csv``, ``best.toml`` and ``convergence.png`` for one objective,
    ``pareto.csv`` and ``pareto.png`` for two). ``progress(done, total, row)`` is called
    after each trial. An objective or constraint may name a summary figure or a
    :data:`DERIVED` one (``stability_margin``).
    """
    if not isinstance(case, Case):
        raise CaseError("case", case, "must be a pistondyn.Case")
    if not isinstance(vary, Mapping):
        raise CaseError(
            "vary",
            vary,
            "must map dotted fields to (low, high), e.g. {'piston.clearance': (2e-6, 6e-6)}",
        )
    if not vary:
        raise CaseError("vary", vary, "needs at least one field LOW:HIGH")
    ranges: dict[str, Range] = {}
    for name, r in vary.items():
        if not isinstance(name, str) or not _is_field(case, name):
            raise CaseError(
                str(name), r, "must be a numeric case field (dotted, e.g. piston.clearance)"
            )
        if isinstance(r, Range):
            ranges[name] = r
            continue
        pair = list(r) if isinstance(r, Sequence) and not isinstance(r, str) else []
        if len(pair) != 2 or not all(
            isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)
            for v in pair
        ):
            raise CaseError(name, r, "must be a Range or a (low, high) pair of numbers")
        ranges[name] = Range.checked(name, float(pair[0]), float(pair[1]))
    if isinstance(objectives, str | Objective):
        objectives = (objectives,)
    objs = tuple(o if isinstance(o, Objective) else Objective.parse(o) for o in objectives)
    if not objs:
        raise CaseError("objective", objectives, "needs at least one objective")
    if len(objs) > 2:
        raise CaseError(
            "objective",
            [o.name for o in objs],
            "one objective (the best design) or two (a Pareto front), not more",
        )
    if len({o.name for o in objs}) != len(objs):
        raise CaseError("objective", [o.name for o in objs], "must not repeat")
    cons = tuple(c if isinstance(c, Constraint) else Constraint.parse(c) for c in constraints)
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise CaseError("trials", trials, "must be an integer >= 1")
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise CaseError("jobs", jobs, "must be an integer >= 1")
    batch = 1 if jobs is None and client is None else (jobs or 1)
    if client is not None:
        batch = max(batch, 2)

    out_dir = None if out is None else Path(out)
    derived = sorted(
        {o.name for o in objs if o.name in DERIVED} | {c.name for c in cons if c.name in DERIVED}
    )
    # A derived figure is read from the trial's stored result: without ``out`` the cases
    # are recorded in a folder of their own, removed at the end.
    scratch = (
        tempfile.TemporaryDirectory(prefix="optimize-") if derived and out_dir is None else None
    )
    cases_dir = (
        out_dir / "cases"
        if out_dir is not None
        else None
        if scratch is None
        else Path(scratch.name)
    )
    try:
        return _study(
            case,
            ranges,
            objs,
            cons,
            trials,
            jobs,
            client,
            out_dir,
            cases_dir,
            derived,
            batch,
            seed,
            progress,
        )
    finally:
        if scratch is not None:
            scratch.cleanup()


def _study(
    case: Case,
    ranges: Mapping[str, Range],
    objs: tuple[Objective, ...],
    cons: tuple[Constraint, ...],
    trials: int,
    jobs: int | None,
    client: Any,
    out_dir: Path | None,
    cases_dir: Path | None,
    derived: Sequence[str],
    batch: int,
    seed: int,
    progress: Callable[[int, int, dict[str, Any]], None] | None,
) -> OptimizeResult:
    import optuna
    import pandas as pd

    from pistondyn.sweep import case_key, load_results, sweep

    storage: Any = None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        from optuna.storages import JournalStorage
        from optuna.storages.journal import JournalFileBackend

        storage = JournalStorage(JournalFileBackend(str(out_dir / "study.log")))
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        storage=storage,
        study_name="pistondyn",
        load_if_exists=True,
        sampler=_sampler(seed, trials),
        directions=[o.direction for o in objs],
    )
    rows: dict[int, dict[str, Any]] = {}
    for t in study.trials:
        if "row" in t.user_attrs:
            rows[t.number] = dict(t.user_attrs["row"])

    def finished() -> int:
        return sum(1 for t in study.trials if t.state.is_finished())

    while finished() < trials:
        n = min(batch, trials - finished())
        asked = [study.ask() for _ in range(n)]
        changes = []
        for tr in asked:
            ch = {
                name: tr.suggest_float(name, r.low, r.high, log=r.log) for name, r in ranges.items()
            }
            changes.append(ch)
        frame = sweep(
            case,
            {name: [ch[name] for ch in changes] for name in ranges},
            zip=True,
            jobs=jobs,
            client=client,
            out=cases_dir,
        )
        by_key = {str(r["key"]): dict(r) for _, r in frame.iterrows()}
        if derived:
            assert cases_dir is not None
            for (_, r), result in zip(
                frame.iterrows(), load_results(cases_dir, frame), strict=True
            ):
                for name in derived:
                    value = math.nan if result is None else _derived(name, result)
                    by_key[str(r["key"])][name] = value
        for tr, ch in zip(asked, changes, strict=True):
            rec = by_key.get(case_key(case.replace(ch)))
            row = _trial_row(tr.number, ch, rec, objs, cons)
            rows[tr.number] = row
            tr.set_user_attr("row", row)
            if row["status"] == "ok":
                for c in cons:
                    tr.set_constraint(str(c), row[f"{c.name}_violation"])
                study.tell(tr, [row[o.name] for o in objs])
            else:
                study.tell(tr, state=optuna.trial.TrialState.FAIL)
            if progress is not None:
                progress(finished(), trials, row)
    table = pd.DataFrame([rows[k] for k in sorted(rows)])
    best: dict[str, Any] | None = None
    best_case: Case | None = None
    pareto = None
    feasible = table[table["feasible"]] if len(table) else table
    if len(objs) == 1 and len(feasible):
        o = objs[0]
        values = feasible[o.name].to_numpy(dtype=float)
        k = int(values.argmax() if o.direction == "maximize" else values.argmin())
        best = {str(c): v for c, v in feasible.iloc[k].items()}
        best_case = case.replace({name: float(best[name]) for name in ranges})
    if len(objs) > 1:
        pareto = pareto_front(feasible, objs)
    if out_dir is not None:
        _write(out_dir, table, objs, best_case, pareto)
    return OptimizeResult(table, objs, cons, best, best_case, pareto, study)


def _is_field(case: Case, name: str) -> bool:
    try:
        value = case.get(name)
    except KeyError:
        return False
    return isinstance(value, int | float) and not isinstance(value, bool)


def _trial_row(
    number: int,
    changes: Mapping[str, float],
    rec: Any,
    objs: Sequence[Objective],
    cons: Sequence[Constraint],
) -> dict[str, Any]:
    row: dict[str, Any] = {"trial": number, **changes}
    status = "failed" if rec is None else str(rec["status"])
    error = "" if rec is None else str(rec.get("error", "") or "")
    if rec is None:
        error = "the case was not run (the sweep was interrupted)"
    ok = status == "ok"
    for o in objs:
        row[o.name] = float(rec[o.column]) if ok else math.nan
    feasible = ok
    for c in cons:
        value = float(rec[c.column]) if ok else math.nan
        row[c.name] = value
        row[f"{c.name}_violation"] = c.violation(value) if ok else math.inf
        feasible = feasible and c.holds(value)
    row["feasible"] = bool(feasible)
    row["status"] = status
    row["error"] = error
    return row


def pareto_front(frame: pd.DataFrame, objs: Sequence[Objective]) -> pd.DataFrame:
    """The rows of ``frame`` no other row dominates (better or equal in every objective,
    better in one), in the order of the first objective."""
    sign = [1.0 if o.direction == "minimize" else -1.0 for o in objs]
    values = [
        [s * float(r[o.name]) for s, o in zip(sign, objs, strict=True)] for _, r in frame.iterrows()
    ]
    keep = []
    for i, a in enumerate(values):
        dominated = any(
            all(bj <= aj for aj, bj in zip(a, b, strict=True))
            and any(bj < aj for aj, bj in zip(a, b, strict=True))
            for j, b in enumerate(values)
            if j != i
        )
        if not dominated:
            keep.append(i)
    front = frame.iloc[keep]
    return front.sort_values(objs[0].name).reset_index(drop=True)


def convergence_figure(table: pd.DataFrame, objective: Objective) -> Figure:
    """The objective of every trial and the best so far, against the trial number."""
    from matplotlib.figure import Figure

    q = _quantity(objective.name, "objective")
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.add_subplot()
    ok = table[table["feasible"]]
    values = ok[objective.name] * q.factor
    best = values.cummax() if objective.direction == "maximize" else values.cummin()
    ax.plot(
        table["trial"],
        table[objective.name] * q.factor,
        "o",
        ms=4,
        color="0.6",
        label="trial (failed or infeasible: absent or grey)",
    )
    ax.plot(ok["trial"], values, "o", ms=4, color="C0", label="feasible trial")
    ax.step(ok["trial"], best, where="post", color="C1", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel(f"{q.label} ({q.unit})")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    return fig


def pareto_figure(table: pd.DataFrame, front: pd.DataFrame, objs: Sequence[Objective]) -> Figure:
    """The first two objectives of every feasible trial, coloured by the minimum film,
    the Pareto front drawn through its points."""
    from matplotlib.figure import Figure

    qx, qy = _quantity(objs[0].name, "objective"), _quantity(objs[1].name, "objective")
    fig = Figure(figsize=(7.5, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ok = table[table["feasible"]]
    colour = "min_film" if "min_film" in table else None
    kw: dict[str, Any] = {"s": 22, "zorder": 2}
    if colour is not None:
        kw.update(c=ok[colour] * 1e6, cmap="viridis")
    sc = ax.scatter(ok[objs[0].name] * qx.factor, ok[objs[1].name] * qy.factor, **kw)
    if colour is not None:
        fig.colorbar(sc, ax=ax, label="minimum film (µm)")
    # The front: a thin line under the points and open rings around them (wider than the
    # points), so that the film colouring of the front's own trials stays visible.
    fx, fy = front[objs[0].name] * qx.factor, front[objs[1].name] * qy.factor
    ax.plot(fx, fy, "-", color="C3", lw=0.9, zorder=1)
    ax.scatter(
        fx,
        fy,
        s=110,
        facecolors="none",
        edgecolors="C3",
        linewidths=1.3,
        zorder=3,
        label="Pareto front",
    )
    ax.set_xlabel(f"{qx.label} ({qx.unit})")
    ax.set_ylabel(f"{qy.label} ({qy.unit})")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    return fig


def _write(
    out: Path,
    table: pd.DataFrame,
    objs: Sequence[Objective],
    best_case: Case | None,
    pareto: pd.DataFrame | None,
) -> None:
    tmp = out / "trials.csv.tmp"
    table.to_csv(tmp, index=False)
    tmp.replace(out / "trials.csv")
    if best_case is not None:
        best_case.to_toml(out / "best.toml")
    if len(objs) == 1 and len(table):
        convergence_figure(table, objs[0]).savefig(out / "convergence.png", dpi=110)
    if pareto is not None:
        pareto.to_csv(out / "pareto.csv", index=False)
        pareto_figure(table, pareto, objs).savefig(out / "pareto.png", dpi=110)
