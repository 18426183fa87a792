"""The ``pistondyn`` command: ``run``, ``sweep`` and ``paper``.

Exit status: 0 on success, 1 on a physical or numerical failure (wall contact,
non-convergence), 2 on bad input (case file, option), 130 when interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pistondyn._core import PistondynError
from pistondyn.case import Case, CaseError
from pistondyn.simulate import CycleReport, NotSettledWarning, Result, simulate

FIGURES = {
    "orbit.png": "orbit_figure",
    "side_force.png": "loads_figure",
    "moments.png": "moments_figure",
    "cylinder_pressure.png": "pressure_figure",
    "film_maps.png": "film_maps_figure",
}


class UsageError(Exception):
    """A bad command-line value (exit status 2)."""


def _load_case(path: str | None) -> Case:
    return Case() if path is None else Case.from_toml(path)


def summary_rows(r: Result) -> list[tuple[str, str, str]]:
    s = r.summary
    return [
        ("friction power", f"{s.friction_power:.3f}", "W"),
        ("oil leakage", f"{s.oil_leakage * 3.6e9:.3f}", "cm³/h"),
        ("minimum film", f"{s.min_film * 1e6:.3f}", "µm"),
        ("  at crank angle", f"{math.degrees(s.min_film_angle):.1f}", "°"),
        ("max eccentricity", f"{s.max_eccentricity_ratio:.3f}", "C"),
        ("cycles simulated", f"{s.cycles}", ""),
        ("settled", "yes" if r.converged else "NO", ""),
        ("stable", "yes" if r.stable else "NO", ""),
    ]


def print_summary(r: Result) -> None:
    rows = summary_rows(r)
    w = max(len(a) for a, _, _ in rows)
    v = max(len(b) for _, b, _ in rows)
    print(r.message)
    for a, b, c in rows:
        print(f"  {a:<{w}}  {b:>{v}} {c}")


def write_run(r: Result, out: Path) -> list[Path]:
    """summary.json, cycle.csv, case.toml, result.npz and the figures; returns the PNGs."""
    from pistondyn import plot

    out.mkdir(parents=True, exist_ok=True)
    s = r.summary
    summary = {
        "friction_power_W": s.friction_power,
        "oil_leakage_m3_s": s.oil_leakage,
        "oil_leakage_cm3_h": s.oil_leakage * 3.6e9,
        "min_film_m": s.min_film,
        "min_film_um": s.min_film * 1e6,
        "min_film_angle_deg": math.degrees(s.min_film_angle),
        "max_eccentricity_ratio": s.max_eccentricity_ratio,
        "cycles": s.cycles,
        "converged": r.converged,
        "stable": r.stable,
        "multipliers": [[m.real, m.imag] for m in r.multipliers],
        "message": r.message,
        "wall_time_s": r.wall_time,
        "periodicity_history": r.periodicity_history,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    r.to_dataframe().to_csv(out / "cycle.csv", index=False)
    r.case.to_toml(out / "case.toml")
    r.save(out / "result.npz")
    pngs = []
    for name, fn in FIGURES.items():
        fig = getattr(plot, fn)(r)
        fig.savefig(out / name, dpi=110)
        pngs.append(out / name)
    return pngs


def _progress_bar(max_cycles: int) -> tuple[Any, Any]:
    from tqdm import tqdm

    bar = tqdm(total=max_cycles, unit="cycle", file=sys.stderr, leave=False, dynamic_ncols=True)

    def update(rep: CycleReport) -> None:
        bar.update(rep.cycle - bar.n)
        post = {"kind": rep.kind}
        if math.isfinite(rep.periodicity_error):
            post["Δorbit/C"] = f"{rep.periodicity_error:.1e}"
        if math.isfinite(rep.distance):
            post["dist/C"] = f"{rep.distance:.1e}"
        bar.set_postfix(post)

    return bar, update


def cmd_run(args: argparse.Namespace) -> int:
    case = _load_case(args.case)
    bar, update = _progress_bar(case.numerics.max_cycles)
    try:
        r = simulate(case, progress=None if args.quiet else update)
    finally:
        bar.close()
    print_summary(r)
    out = Path(args.out)
    pngs = write_run(r, out)
    print(f"wrote {out}/summary.json, {out}/cycle.csv and figures:")
    for p in pngs:
        print(f"  {p}")
    return 0 if r.converged else 1


def _parse_value(text: str) -> Any:
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def parse_vary(items: Sequence[str]) -> dict[str, list[Any]]:
    vary: dict[str, list[Any]] = {}
    for item in items:
        name, sep, values = item.partition("=")
        if not sep or not name or not values:
            raise UsageError(
                f"--vary {item!r}: expected FIELD=V1,V2,... (e.g. piston.clearance=2e-6,3e-6)"
            )
        vary[name.strip()] = [_parse_value(v.strip()) for v in values.split(",") if v.strip()]
    return vary


def cmd_sweep(args: argparse.Namespace) -> int:
    from pistondyn import plot
    from pistondyn.sweep import load_results, sweep

    case = _load_case(args.case)
    vary = parse_vary(args.vary)
    if args.jobs is not None and args.jobs < 1:
        raise UsageError(f"--jobs {args.jobs}: must be >= 1")
    out = Path(args.out)
    client = None
    if args.dask:
        from distributed import Client

        client = Client(args.dask)  # type: ignore[no-untyped-call]

    def progress(done: int, total: int, rec: dict[str, Any]) -> None:
        vals = ", ".join(f"{k}={v}" for k, v in rec["values"].items())
        extra = (
            f"{rec['friction_power_W']:.3f} W, {rec['oil_leakage_cm3_h']:.3f} cm³/h, "
            f"{rec['min_film_um']:.3f} µm"
            if rec["status"] == "ok"
            else rec["error"]
        )
        print(f"[{done}/{total}] {vals}: {rec['status']} — {extra}", file=sys.stderr)

    try:
        frame = sweep(
            case, vary, jobs=args.jobs, client=client, zip=args.zip, out=out, progress=progress
        )
    finally:
        if client is not None:
            client.close()  # type: ignore[no-untyped-call]
    print(frame.drop(columns=["key"]).to_string(index=False))
    ok = frame[frame["status"] == "ok"]
    pairs = [
        (", ".join(f"{k}={row[k]}" for k in vary), r)
        for (_, row), r in zip(ok.iterrows(), load_results(out, ok), strict=True)
        if r is not None
    ]
    if pairs:
        plot.pin_orbits_figure(pairs).savefig(out / "pin_orbits.png", dpi=110)
        values = next(iter(vary.values()))
        numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
        if len(vary) == 1 and numeric:
            (name,) = vary
            x = [r.case.get(name) for _, r in pairs]
            power = [r.summary.friction_power for _, r in pairs]
            leak = [r.summary.oil_leakage for _, r in pairs]
            plot.trend_figure(x, power, leak, name).savefig(out / "trends.png", dpi=110)
    print(f"wrote {out}/sweep.csv and {out}/pin_orbits.png")
    return 0 if len(ok) == len(frame) else 1


def cmd_paper(args: argparse.Namespace) -> int:
    from pistondyn.paper import reproduce

    report = reproduce(Path(args.out), jobs=args.jobs, quick=args.quick)
    print(f"wrote {report}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="pistondyn",
        description="Secondary dynamics of the ringless piston of a reciprocating compressor: "
        "orbit, friction power, oil leakage and minimum film thickness.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="settle one case and write its summary, series and figures")
    run.add_argument("case", nargs="?", help="case file (TOML); default: the paper's baseline")
    run.add_argument("--out", default="out", help="output folder (default: out/)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=cmd_run)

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
    sw.set_defaults(func=cmd_sweep)

    pa = sub.add_parser("paper", help="reproduce the paper's Table 2 and Figs. 2-9 into report.md")
    pa.add_argument("--out", default="out/paper", help="output folder (default: out/paper/)")
    pa.add_argument(
        "--jobs", type=int, default=None, help="local worker processes (default: all cores)"
    )
    pa.add_argument("--quick", action="store_true", help="coarse grid (24×8) for a fast look")
    pa.set_defaults(func=cmd_paper)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    import warnings

    warnings.simplefilter("ignore", NotSettledWarning)  # reported in the summary instead
    try:
        code: int = args.func(args)
    except (CaseError, UsageError) as err:
        print(f"pistondyn: error: {err}", file=sys.stderr)
        return 2
    except PistondynError as err:
        print(f"pistondyn: {type(err).__name__}: {err}", file=sys.stderr)
        return 1
    except (ValueError, OSError, ImportError) as err:
        # Bad input the case rules do not cover (e.g. an unwritable --out, an unreachable
        # --dask address, a missing optional dependency).
        print(f"pistondyn: error: {type(err).__name__}: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "pistondyn: interrupted; finished cases are kept — rerun the same command to go on",
            file=sys.stderr,
        )
        return 130
    return code


if __name__ == "__main__":
    sys.exit(main())
