"""The ``pistondyn`` command: ``run``, ``sweep``, ``map``, ``paper``, ``states``,
``stability`` and ``optimize``.

Exit status: 0 on success, 1 on a physical or numerical failure (wall contact,
non-convergence, an orbit that did not settle), 2 on bad input (case file, option, an
output folder that cannot be written), 130 when interrupted. ``stability`` maps where the
orbit settles and where it does not: a point that drifts is its answer, not a failure, so
it exits 0 once the map is written (1 only when no point produced a cycle).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, Any

from pistondyn import units
from pistondyn.case import Case
from pistondyn.errors import (
    CaseError,
    NotSettledWarning,
    PistondynError,
    PlausibilityWarning,
    UsageError,
)
from pistondyn.result import Result
from pistondyn.settle import CycleReport
from pistondyn.simulate import simulate

FIGURES = {
    "orbit.png": "orbit_figure",
    "side_force.png": "loads_figure",
    "moments.png": "moments_figure",
    "cylinder_pressure.png": "pressure_figure",
    "film_maps.png": "film_maps_figure",
}
WEAR_FIGURE = "wear_map.png"
"""Written beside :data:`FIGURES` when the cycle has asperity contact
(:func:`pistondyn.plot.wear_map_figure`)."""
BORE_FIGURE = "bore_film.png"
"""Written beside :data:`FIGURES` when the case feeds the film from the bore
(``oil.supply = "bore_film"``; :func:`pistondyn.plot.bore_film_figure`)."""


def _load_case(path: str | None) -> Case:
    return Case() if path is None else Case.from_toml(path)


def writable_dir(path: str | Path, option: str = "--out") -> Path:
    """Create ``path`` if needed and prove it writable, before any simulation. An empty
    name is refused (it would write into the current folder unasked)."""
    if not str(path).strip():
        raise UsageError(f"{option} {str(path)!r}: empty folder name; give a folder, e.g. out")
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".pistondyn-write-test-"):
            pass
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise UsageError(f"{option} {path}: cannot write there ({reason})") from err
    return out


def summary_rows(r: Result) -> list[tuple[str, str, str]]:
    s = r.summary
    rows = [
        (q.label, q.text(getattr(s, q.name)), "" if q.unit == "-" else q.unit)
        for q in units.SUMMARY
        if not (q.optional and not math.isfinite(getattr(s, q.name)))
    ]
    rows += [
        ("cycles simulated", f"{s.cycles}", ""),
        ("settled", _settled_text(r), ""),
        ("stable", "yes" if r.stable else "NO", ""),
        ("asperity contact at", s.contact_text(), ""),
    ]
    if r.other_states is not None:
        c = r.case.piston.clearance
        others = ", ".join(f"({a / c:+.3f}, {b / c:+.3f}) C" for a, b in r.other_states)
        rows.append(("other settled states", others or "none found", ""))
    if s.grid_check:
        rows.append(("coarser-grid check", s.grid_check, ""))
    if r.drift is not None:
        for name, v in zip(
            ("drift of the crown", "drift of the skirt bottom"), r.drift, strict=True
        ):
            rows.append((name, f"{v * 1e6:+.4g}", "µm/cycle"))
    return rows


def _settled_text(r: Result) -> str:
    """``yes``, ``NO (drifting)``, ``NO``; with ``— GRID-DEPENDENT`` when the coarser grid's
    verdict differs (``numerics.verdict_check``)."""
    own = "yes" if r.converged else "NO (drifting)" if r.drifting else "NO"
    if r.status == "grid_dependent":
        own += " — GRID-DEPENDENT: the coarser grid gives another verdict"
    return own


SHORT_VALUE = 24
"""Summary values up to this length are aligned in a column."""


def print_summary(r: Result) -> None:
    rows = summary_rows(r)
    w = max(len(a) for a, _, _ in rows)
    # Numbers right-aligned in one column; a sentence (the grid check) left as it is.
    v = max((len(b) for _, b, _ in rows if len(b) <= SHORT_VALUE), default=0)
    print(r.message)
    for a, b, c in rows:
        value = f"{b:>{v}}" if len(b) <= SHORT_VALUE else b
        print(f"  {a:<{w}}  {value} {c}".rstrip())
    for doubt in r.summary.plausibility:
        print(f"  physically doubtful: {doubt}")


def summary_dict(r: Result) -> dict[str, Any]:
    """The content of ``summary.json`` (non-finite numbers as ``None``)."""
    s = r.summary
    out: dict[str, Any] = dict(units.summary_values(s))
    out.update(
        cycles=s.cycles,
        status=r.status,
        converged=r.converged,
        stable=r.stable,
        drift_m_per_cycle=None if r.drift is None else list(r.drift),
        multistable=s.multistable,
        other_states_m=None if r.other_states is None else [list(x) for x in r.other_states],
        contact_ranges_deg=[[math.degrees(a), math.degrees(b)] for a, b in s.contact_ranges],
        content_periodicity_history=r.content_periodicity_history,
        plausibility=list(s.plausibility),
        grid_check=None if r.grid_check is None else r.grid_check.to_dict(),
        grid_check_text=s.grid_check,
        multipliers=[[m.real, m.imag] for m in r.multipliers],
        message=r.message,
        wall_time_s=r.wall_time,
        periodicity_history=r.periodicity_history,
        distance_history=r.distance_history,
    )
    return dict(units.json_safe(out))


def write_run(r: Result, out: Path, film_angle: float | None = None) -> list[Path]:
    """summary.json, cycle.csv, case.toml, result.npz and the figures; returns the PNGs."""
    from pistondyn import plot

    out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(summary_dict(r), indent=2, allow_nan=False)
    (out / "summary.json").write_text(text + "\n", encoding="utf-8")
    r.to_dataframe().to_csv(out / "cycle.csv", index=False)
    r.case.to_toml(out / "case.toml")
    r.save(out / "result.npz")
    pngs = []
    for name, fn in FIGURES.items():
        if fn == "film_maps_figure":
            fig = plot.film_maps_figure(r, angle_deg=film_angle)
        else:
            fig = getattr(plot, fn)(r)
        fig.savefig(out / name, dpi=110)
        pngs.append(out / name)
    # Where the wear falls, when the cycle has asperity contact (else no figure, and none
    # left over from an earlier run into the same folder).
    wear = out / WEAR_FIGURE
    if r.summary.contact_ranges:
        plot.wear_map_figure(r).savefig(wear, dpi=110)
        pngs.append(wear)
    else:
        wear.unlink(missing_ok=True)
    # The oil on the bore over the cycle, when the ends are fed from it (likewise).
    bore = out / BORE_FIGURE
    if r.case.oil.supply == "bore_film":
        plot.bore_film_figure(r).savefig(bore, dpi=110)
        pngs.append(bore)
    else:
        bore.unlink(missing_ok=True)
    return pngs


def progress_bar(
    tol: float, file: IO[str] | None = None
) -> tuple[Any, Callable[[CycleReport], None]]:
    """A bar of the progress toward settling: the distance to the settled orbit on a log
    scale, from the first estimate (0 %) down to the tolerance (100 %), and the cycles so
    far — no total of cycles, which nobody knows in advance. Without a distance estimate
    (``numerics.settle = "plain"``) the orbit's change over the cycle against the same
    tolerance."""
    from tqdm import tqdm

    bar = tqdm(
        total=100,
        file=sys.stderr if file is None else file,
        leave=False,
        dynamic_ncols=True,
        bar_format="settling {percentage:3.0f}%|{bar}| {desc}",
    )
    first: dict[str, float] = {}

    def update(rep: CycleReport) -> None:
        post = f"cycle {rep.cycle} ({rep.kind})"
        # The estimated distance (envelope); without one (plain cycling, or before the
        # first Jacobian) the change of the orbit over the cycle, against the same tol.
        if math.isfinite(rep.distance) and rep.distance > 0:
            what, value = "distance", rep.distance
        elif math.isfinite(rep.periodicity_error) and rep.periodicity_error > 0:
            what, value = "change per cycle", rep.periodicity_error
        else:
            what, value = "", math.nan
        if what:
            start = first.setdefault(what, max(value, tol * 10.0))
            done = math.log(start / value) / math.log(start / tol)
            bar.n = round(100 * min(max(done, 0.0), 1.0))
            post += f", {what} {value:.1e} C → {tol:.0e} C"
        bar.set_description_str(post, refresh=False)
        bar.refresh()

    return bar, update


def cmd_run(args: argparse.Namespace) -> int:
    case = _load_case(args.case)
    out = writable_dir(args.out)
    if args.quiet:
        r = simulate(case)
    else:
        bar, update = progress_bar(case.numerics.periodic_tol)
        try:
            r = simulate(case, progress=update)
        finally:
            bar.close()
    print_summary(r)
    pngs = write_run(r, out, film_angle=args.film_angle)
    print(f"wrote {out}/summary.json, {out}/cycle.csv and figures:")
    for p in pngs:
        print(f"  {p}")
    # A grid-dependent verdict is not a result: exit 1 as for a state that did not settle.
    return 0 if r.status == "ok" else 1


def _parse_value(text: str) -> Any:
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    return text


def _no_repeat(name: str, seen: dict[str, str], item: str) -> None:
    """Refuse a second ``--vary`` of one field (it would silently replace the first)."""
    if name in seen:
        raise UsageError(
            f"--vary {item!r}: {name} is already varied (--vary {seen[name]!r}); give each "
            "field once, with all its values"
        )
    seen[name] = item


def parse_vary(items: Sequence[str]) -> dict[str, list[Any]]:
    vary: dict[str, list[Any]] = {}
    seen: dict[str, str] = {}
    for item in items:
        name, sep, values = item.partition("=")
        if not sep or not name.strip() or not values.strip():
            raise UsageError(
                f"--vary {item!r}: expected FIELD=V1,V2,... (e.g. piston.clearance=2e-6,3e-6)"
            )
        _no_repeat(name.strip(), seen, item)
        vary[name.strip()] = [_parse_value(v.strip()) for v in values.split(",") if v.strip()]
    return vary


def _record_text(rec: dict[str, Any]) -> str:
    if rec["status"] in ("failed", "drifting", "grid_dependent"):
        return str(rec["error"])
    figures = ", ".join(
        q.format(rec[q.si_key]) for q in (units.FRICTION_POWER, units.OIL_LEAKAGE, units.MIN_FILM)
    )
    if rec.get("plausibility"):
        figures += f" (physically doubtful: {rec['plausibility']})"
    return figures


def _case_progress(done: int, total: int, rec: dict[str, Any]) -> None:
    """A sweep's line per finished case, to stderr."""
    vals = ", ".join(f"{k}={v}" for k, v in rec["values"].items())
    print(f"[{done}/{total}] {vals}: {rec['status']} — {_record_text(rec)}", file=sys.stderr)


def workers(args: argparse.Namespace) -> Any:
    """Check ``--jobs``; the Dask client of ``--dask`` (``None``: local processes)."""
    if args.jobs is not None and args.jobs < 1:
        raise UsageError(f"--jobs {args.jobs}: must be >= 1")
    if not args.dask:
        return None
    from distributed import Client

    return Client(args.dask)  # type: ignore[no-untyped-call]


def cmd_sweep(args: argparse.Namespace) -> int:
    from pistondyn import plot
    from pistondyn.sweep import _write_atomic as write_atomic
    from pistondyn.sweep import load_results, sweep

    case = _load_case(args.case)
    vary = parse_vary(args.vary)
    out = writable_dir(args.out)
    client = workers(args)

    try:
        frame = sweep(
            case,
            vary,
            jobs=args.jobs,
            client=client,
            zip=args.zip,
            out=out,
            progress=_case_progress,
        )
    finally:
        if client is not None:
            client.close()
    shown = [
        *vary,
        "status",
        *(q.key for q in (units.FRICTION_POWER, units.OIL_LEAKAGE, units.MIN_FILM)),
        "max_eccentricity_ratio",
        "cycles",
        "stable",
        "contact",
        "plausibility",
        "error",
    ]
    print(frame[shown].to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    ok = frame[frame["status"] == "ok"]
    pairs = [
        ({k: row[k] for k in vary}, r)
        for (_, row), r in zip(ok.iterrows(), load_results(out, ok), strict=True)
        if r is not None
    ]
    wrote = [out / "sweep.csv"]
    if pairs:
        # Renamed into place: another sweep on the same folder may write the figures too.
        orbits = plot.pin_orbits_figure(pairs)
        write_atomic(out / "pin_orbits.png", lambda p: orbits.savefig(p, dpi=110, format="png"))
        wrote.append(out / "pin_orbits.png")
        values = next(iter(vary.values()))
        numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
        if len(vary) == 1 and numeric:
            (name,) = vary
            x = [r.case.get(name) for _, r in pairs]
            fig = plot.trend_figure(name, x, [r.summary for _, r in pairs])
            write_atomic(out / "trends.png", lambda p: fig.savefig(p, dpi=110, format="png"))
            wrote.append(out / "trends.png")
    print("wrote " + ", ".join(str(p) for p in wrote))
    return 0 if len(ok) == len(frame) else 1


def temperature_list(option: str, text: str) -> list[float]:
    """``"-30,-23.3,-10"`` as temperatures (°C): finite numbers, each once."""
    items = [t.strip() for t in text.split(",")]
    if not text.strip() or any(not t for t in items):
        raise UsageError(
            f"{option} {text!r}: expected temperatures in °C separated by commas, e.g. "
            f"{option}=-30,-23.3,-10 (with '=' when the first is negative)"
        )
    out: list[float] = []
    for t in items:
        try:
            v = float(t)
        except ValueError:
            raise UsageError(f"{option} {text!r}: {t!r} is not a temperature (°C)") from None
        if not math.isfinite(v):
            raise UsageError(f"{option} {text!r}: {t!r} must be a finite temperature (°C)")
        if v in out:
            raise UsageError(f"{option} {text!r}: {t} °C is given twice; give each once")
        out.append(v)
    return out


MAP_SHOWN = (
    units.FRICTION_POWER,
    units.OIL_LEAKAGE,
    units.OIL_LEAKAGE_MASS,
    units.MIN_FILM,
    units.BY_NAME["indicated_power"],
    units.BY_NAME["friction_share"],
)
"""The figures ``pistondyn map`` prints per point (the CSV has every summary column)."""


def cmd_map(args: argparse.Namespace) -> int:
    from pistondyn.envelope import CONDENSING, EVAPORATING, envelope_figure, rating_map
    from pistondyn.sweep import _write_atomic as write_atomic

    evaporating = temperature_list("--evaporating", args.evaporating)
    condensing = temperature_list("--condensing", args.condensing)
    case = _load_case(args.case)
    if case.operating.refrigerant is None:
        raise UsageError(
            f"{args.case}: no operating.refrigerant; a map is a refrigerant's envelope. Add "
            'under [operating] refrigerant = "R134a" (a CoolProp fluid name) and '
            'rating_point = "ashrae_lbp" (or the return gas, suction_temperature = 32.2 °C), '
            "and leave suction_pressure and discharge_pressure unset: the map takes the "
            "pressures at saturation"
        )
    if not any(c > e for e in evaporating for c in condensing):
        raise UsageError(
            f"--condensing {args.condensing!r}: no temperature above an evaporating one "
            f"(--evaporating {args.evaporating!r}); a point needs condensing > evaporating"
        )
    out = writable_dir(args.out)
    client = workers(args)

    try:
        frame = rating_map(
            case, evaporating, condensing, jobs=args.jobs, out=out, client=client,
            progress=_case_progress,
        )  # fmt: skip
    finally:
        if client is not None:
            client.close()
    write_atomic(out / "envelope.csv", lambda p: frame.to_csv(p, index=False))
    fig = envelope_figure(frame, case.operating.refrigerant)
    write_atomic(out / "envelope.png", lambda p: fig.savefig(p, dpi=110, format="png"))
    shown = frame[[EVAPORATING, CONDENSING, "status"]].rename(
        columns={EVAPORATING: "evaporating_C", CONDENSING: "condensing_C"}
    )
    shown["suction_kPa"] = frame["suction_pressure_Pa"] * 1e-3
    shown["discharge_kPa"] = frame["discharge_pressure_Pa"] * 1e-3
    for q in MAP_SHOWN:
        shown[q.key] = frame[q.key]
    print(shown.to_string(index=False, float_format=lambda v: f"{v:.6g}", na_rep="—"))
    print(f"wrote {out / 'envelope.csv'}, {out / 'envelope.png'} (the points in {out / 'cases'})")
    return 0 if bool((frame["status"] == "ok").all()) else 1


def cmd_paper(args: argparse.Namespace) -> int:
    from pistondyn.paper import reproduce

    base = None if args.case is None else Case.from_toml(args.case)
    out = writable_dir(args.out)
    report = reproduce(out, jobs=args.jobs, quick=args.quick, base=base)
    print(f"wrote {report}")
    return 0


def cmd_states(args: argparse.Namespace) -> int:
    from pistondyn.states import basin_figure, settled_states

    case = _load_case(args.case)
    if args.grid < 1:
        raise UsageError(f"--grid {args.grid}: must be >= 1")
    if args.threads is not None and args.threads < 1:
        raise UsageError(f"--threads {args.threads}: must be >= 1")
    out = writable_dir(args.out)

    def progress(text: str) -> None:
        print(text, file=sys.stderr)

    found = settled_states(
        case,
        grid=args.grid,
        progress=None if args.quiet else progress,
        threads=args.threads,
    )
    c = case.piston.clearance
    rows = []
    for s in found.states:
        sm = s.result.summary
        rows.append(
            {
                "kind": s.kind,
                "e_top_C": s.start[0] / c,
                "e_bottom_C": s.start[1] / c,
                "multiplier_1": _mult_text(s.multipliers[0]),
                "multiplier_2": _mult_text(s.multipliers[1]),
                units.FRICTION_POWER.key: units.FRICTION_POWER.display(sm.friction_power),
                units.OIL_LEAKAGE.key: units.OIL_LEAKAGE.display(sm.oil_leakage),
                units.MIN_FILM.key: units.MIN_FILM.display(sm.min_film),
                "basin_fraction": s.basin_fraction,
            }
        )
    import pandas as pd

    table = pd.DataFrame(rows)
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    stray = sum(1 for r in found.reached if r is None)
    if stray:
        print(f"{stray} of {len(found.starts)} starts reached no settled state")
    table.to_csv(out / "states.csv", index=False)
    basin_figure(found, case).savefig(out / "basins.png", dpi=110)
    print(f"wrote {out / 'states.csv'}, {out / 'basins.png'}")
    return 0 if found.states else 1


def cmd_stability(args: argparse.Namespace) -> int:
    from pistondyn.stability import stability_map

    case = _load_case(args.case)
    vary = parse_vary(args.vary)
    if args.states is not None and args.states < 1:
        raise UsageError(f"--states {args.states}: must be >= 1 (starts per axis)")
    out = writable_dir(args.out)
    client = workers(args)

    try:
        found = stability_map(
            case,
            vary,
            states=args.states,
            jobs=args.jobs,
            client=client,
            out=out,
            progress=_case_progress,
        )
    finally:
        if client is not None:
            client.close()
    frame = found.frame.copy()
    frame["drift_um_per_cycle"] = frame["drift_rate_m_per_cycle"] * 1e6
    shown = [
        *found.fields,
        "status",
        "verdict",
        "mu_max",
        "stability_margin",
        "drift_um_per_cycle",
        *(q.key for q in (units.FRICTION_POWER, units.OIL_LEAKAGE, units.MIN_FILM)),
        "contact",
        *(["stable_states", "unstable_states"] if args.states is not None else []),
    ]
    print(frame[shown].to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    print(f"wrote {out / 'stability.csv'}, {out / 'stability.png'}")
    return 0 if bool((found.frame["status"] != "failed").any()) else 1


def _mult_text(m: complex) -> str:
    return f"{m.real:.6f}" if abs(m.imag) < 1e-12 else f"{m.real:.6f}{m.imag:+.6f}j"


def shown_figure(name: str, value: float) -> str:
    """A summary figure in its display unit (``"4.142 cm³/h"``), any other value as
    ``6g``."""
    q = units.BY_NAME.get(name)
    return f"{value:.6g}" if q is None else q.format(value)


def cmd_optimize(args: argparse.Namespace) -> int:
    from pistondyn.optimize import Range, optimize

    case = _load_case(args.case)
    ranges: dict[str, Range] = {}
    seen: dict[str, str] = {}
    for item in args.vary:
        name, sep, text = item.partition("=")
        if not sep or not name.strip() or not text.strip():
            raise UsageError(
                f"--vary {item!r}: expected FIELD=LOW:HIGH (e.g. piston.clearance=2e-6:6e-6)"
            )
        _no_repeat(name.strip(), seen, item)
        ranges[name.strip()] = Range.parse(name.strip(), text.strip())
    objectives = args.objective or ["friction_power"]
    if len(objectives) > 2:
        raise UsageError(
            f"--objective given {len(objectives)} times: one objective (the best design) or "
            "two (a Pareto front)"
        )
    from pistondyn.optimize import Objective

    args.objective_names = [Objective.parse(o).name for o in objectives]
    out = writable_dir(args.out)
    client = workers(args)

    def progress(done: int, total: int, row: dict[str, Any]) -> None:
        vals = ", ".join(f"{k}={row[k]:.6g}" for k in ranges)
        what = (
            ", ".join(f"{o}={shown_figure(o, row[o])}" for o in args.objective_names)
            if row["status"] == "ok"
            else row["error"]
        )
        flag = "" if row["feasible"] or row["status"] != "ok" else " (infeasible)"
        print(f"[{done}/{total}] {vals}: {row['status']}{flag} — {what}", file=sys.stderr)

    try:
        r = optimize(
            case,
            ranges,
            objectives=objectives,
            constraints=args.constraint or [],
            trials=args.trials,
            jobs=args.jobs,
            client=client,
            out=out,
            progress=progress,
        )
    finally:
        if client is not None:
            client.close()
    if len(r.objectives) == 1:
        if r.best is None:
            print("no feasible trial")
            return 1
        print("best trial:")
        for k in (*ranges, *args.objective_names, *(c.name for c in r.constraints)):
            print(f"  {k} = {shown_figure(k, r.best[k])}")
        print(f"wrote {out / 'trials.csv'}, {out / 'best.toml'}, {out / 'convergence.png'}")
    else:
        assert r.pareto is not None
        front = r.pareto[[*ranges, *args.objective_names]].copy()
        for o in args.objective_names:  # in the figure's units (cm³/h, µm, …)
            if o in units.BY_NAME:
                q = units.BY_NAME[o]
                front[o] = front[o] * q.factor
                front = front.rename(columns={o: q.key})
        print(front.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
        print(f"wrote {out / 'trials.csv'}, {out / 'pareto.csv'}, {out / 'pareto.png'}")
    return 0


RUN_INTERRUPTED = "pistondyn: interrupted; the run did not finish"
SWEEP_INTERRUPTED = (
    "pistondyn: interrupted; finished cases are kept — rerun the same command to go on"
)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="pistondyn",
        description="Secondary dynamics of the ringless piston of a reciprocating compressor: "
        "orbit, friction power, oil leakage and minimum film thickness.",
    )
    p.add_argument("--version", action="version", version=f"pistondyn {_version()}")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="settle one case and write its summary, series and figures")
    run.add_argument("case", nargs="?", help="case file (TOML); default: the paper's baseline")
    run.add_argument("--out", default="out", help="output folder (default: out/)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument(
        "--film-angle",
        type=finite_float,
        metavar="DEG",
        help="crank angle (° from TDC) of the film maps (default: that of peak film force)",
    )
    run.set_defaults(func=cmd_run, interrupted=RUN_INTERRUPTED)

    sw = sub.add_parser("sweep", help="run a grid of cases in parallel (resumable)")
    sw.add_argument("case", help="case file (TOML) the sweep starts from")
    sw.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="FIELD=V1,V2,...",
        help="dotted case field and its values; repeat for more fields (grid of all combinations)",
    )
    sw.add_argument(
        "--zip", action="store_true", help="pair the --vary lists instead of a full grid"
    )
    sw.add_argument(
        "--jobs", type=int, default=None, help="local worker processes (default: all cores)"
    )
    sw.add_argument("--dask", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://host:8786")
    sw.add_argument("--out", default="out/sweep", help="output folder (default: out/sweep/)")
    sw.set_defaults(func=cmd_sweep, interrupted=SWEEP_INTERRUPTED)

    mp = sub.add_parser(
        "map",
        help="a refrigerant case over evaporating × condensing temperatures: friction power "
        "and minimum film over the envelope (resumable)",
    )
    mp.add_argument("case", help="case file (TOML) with operating.refrigerant")
    mp.add_argument(
        "--evaporating",
        required=True,
        metavar="T1,T2,...",
        help="evaporating temperatures (°C); with '=' when the first is negative: "
        "--evaporating=-30,-23.3,-10",
    )
    mp.add_argument(
        "--condensing",
        required=True,
        metavar="T1,T2,...",
        help="condensing temperatures (°C), e.g. --condensing=45,54.4,65; only the points "
        "with condensing above evaporating are run",
    )
    mp.add_argument(
        "--jobs", type=int, default=None, help="local worker processes (default: all cores)"
    )
    mp.add_argument("--dask", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://host:8786")
    mp.add_argument("--out", default="out/map", help="output folder (default: out/map/; resumable)")
    mp.set_defaults(func=cmd_map, interrupted=SWEEP_INTERRUPTED)

    pa = sub.add_parser("paper", help="reproduce the paper's Table 2 and Figs. 2-9 into report.md")
    pa.add_argument(
        "case",
        nargs="?",
        help="case file (TOML) the studies start from, e.g. another cavitation model "
        "(default: the paper's baseline)",
    )
    pa.add_argument("--out", default="out/paper", help="output folder (default: out/paper/)")
    pa.add_argument(
        "--jobs", type=int, default=None, help="local worker processes (default: all cores)"
    )
    pa.add_argument("--quick", action="store_true", help="coarse grid (24×8) for a fast look")
    pa.set_defaults(func=cmd_paper, interrupted=SWEEP_INTERRUPTED)

    stt = sub.add_parser(
        "states", help="every settled state with its kind, multipliers and basin of attraction"
    )
    stt.add_argument("case", nargs="?", help="case file (TOML); default: the paper's baseline")
    stt.add_argument(
        "--grid", type=int, default=4, help="starts per axis inside the clearance (default 4)"
    )
    stt.add_argument(
        "--threads",
        type=int,
        default=None,
        help="starts settled side by side (default: every core; the same result for any)",
    )
    stt.add_argument("--out", default="out/states", help="output folder (default: out/states/)")
    stt.add_argument("--quiet", action="store_true", help="no progress lines")
    stt.set_defaults(func=cmd_states, interrupted=RUN_INTERRUPTED)

    sm = sub.add_parser(
        "stability",
        help="a stability map over two fields: |mu|max of the settled orbit, or the drift rate",
    )
    sm.add_argument("case", help="case file (TOML) the map starts from")
    sm.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="FIELD=V1,V2,...",
        help="dotted case field and its values (SI numbers); give exactly two, the map's axes",
    )
    sm.add_argument(
        "--states",
        type=int,
        default=None,
        metavar="N",
        help="also find every settled state of each point from N×N starts (pistondyn states)",
    )
    sm.add_argument(
        "--jobs", type=int, default=None, help="local worker processes (default: all cores)"
    )
    sm.add_argument("--dask", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://host:8786")
    sm.add_argument(
        "--out", default="out/stability", help="output folder (default: out/stability/; resumable)"
    )
    sm.set_defaults(func=cmd_stability, interrupted=SWEEP_INTERRUPTED)

    op = sub.add_parser("optimize", help="the best design, or the Pareto front, over a box")
    op.add_argument("case", help="case file (TOML) the search starts from")
    op.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="FIELD=LOW:HIGH[:log]",
        help="dotted case field and its interval (SI); repeat for more fields",
    )
    op.add_argument(
        "--objective",
        action="append",
        metavar="[max:]NAME",
        help="summary figure to minimise (max: to maximise), e.g. friction_power, or "
        "stability_margin (1 - |mu|max); repeat for a Pareto front (default: friction_power)",
    )
    op.add_argument(
        "--constraint",
        action="append",
        metavar="'NAME OP VALUE'",
        help="e.g. 'min_film >= 1.5e-6' (SI) or 'stability_margin >= 0.02'; repeat for more",
    )
    op.add_argument("--trials", type=int, default=40, help="cases to simulate (default 40)")
    op.add_argument("--jobs", type=int, default=None, help="local worker processes")
    op.add_argument("--dask", metavar="ADDRESS", help="run on a Dask cluster")
    op.add_argument("--out", default="out/optimize", help="output folder (resumable study)")
    op.set_defaults(func=cmd_optimize, interrupted=SWEEP_INTERRUPTED)
    return p


def finite_float(text: str) -> float:
    """An option's number that must be finite (``nan``, ``inf`` refused)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number")
    return x


def _version() -> str:
    """The installed package's version (its metadata; Cargo.toml is the one source)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("pistondyn")
    except PackageNotFoundError:
        return "unknown"


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        # An unsettled or doubtful state is reported in the summary, the progress lines and
        # the report instead; other warnings (a sweep record moved aside) are shown.
        warnings.simplefilter("ignore", NotSettledWarning)
        warnings.simplefilter("ignore", PlausibilityWarning)
        try:
            code: int = args.func(args)
        except (CaseError, UsageError) as err:
            print(f"pistondyn: error: {err}", file=sys.stderr)
            return 2
        except PistondynError as err:
            print(f"pistondyn: {type(err).__name__}: {err}", file=sys.stderr)
            return 1
        except (ValueError, OSError, ImportError) as err:
            # Bad input the case rules do not cover (e.g. an unreachable --dask address,
            # a missing optional dependency).
            print(f"pistondyn: error: {type(err).__name__}: {err}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print(args.interrupted, file=sys.stderr)
            return 130
    return code


if __name__ == "__main__":
    sys.exit(main())
