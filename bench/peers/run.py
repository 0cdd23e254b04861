"""Command line of the peer benchmark: every solver on every problem, one table, one JSON file.

PYTHONPATH=bench python -m peers [--solvers a,b] [--robots r,s] [--cases free,limits]
                                 [--steps N] [--repeats R] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import logging
import platform
import sys
import time
from importlib import metadata
from pathlib import Path

from . import robots
from .harness import WARMUP_STEPS, SolverUnavailable, run_closed_loop, summarize
from .problem import CASES, DT_S, STEPS
from .solvers import SOLVERS, STRICT, load

DEFAULT_JSON = Path(__file__).with_name("results.json")
PACKAGES = (
    "aeroqp",
    "pin",
    "pin-pink",
    "mink",
    "mujoco",
    "placo",
    "daqp",
    "embodik",
    "qpsolvers",
    "quadprog",
    "proxsuite",
    "numpy",
)


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def run_benchmark(
    solvers: list[str],
    robot_names: list[str],
    cases: list[str],
    steps: int = STEPS,
    repeats: int = 1,
    warmup: int = WARMUP_STEPS,
    log=print,
) -> dict:
    """Runs every (robot, case, solver) ``repeats`` times, interleaving solvers within each repeat.

    Timing of a (robot, case, solver) is the repeat with the lowest median (the least disturbed by other load
    on the machine); tracking and limit metrics are deterministic and come from the same repeat.
    Returns the JSON-ready result: ``meta``, ``results`` (one row per run) and ``skipped``.
    """
    if not 0 <= warmup < steps:
        raise ValueError(f"warmup: expected 0 <= warmup < steps = {steps}, got {warmup}")
    if repeats < 1:
        raise ValueError(f"repeats: expected >= 1, got {repeats}")
    factories, skipped = {}, []
    for name in solvers:
        try:
            factories[name] = load(name)
        except SolverUnavailable as exc:
            skipped.append({"solver": name, "reason": str(exc)})
            log(f"skipping {name}: {exc}")
    rows = []
    for robot in robot_names:
        for case in cases:
            problem = robots.problem(robot, case, steps)
            runs: dict[str, list[dict]] = {name: [] for name in factories}
            for _ in range(repeats):
                for name, factory in factories.items():
                    runs[name].append(_one_run(problem, name, factory, warmup))
            best = {name: _least_disturbed(rs) for name, rs in runs.items()}
            _add_ratios(best)
            rows.extend(best.values())
            log(format_table([r for r in best.values()], title=f"{robot} / {case}"))
    return {
        "meta": {
            "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "python": sys.version.split()[0],
            "machine": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "packages": _versions(),
            "steps": steps,
            "warmup_steps": warmup,
            "dt_s": DT_S,
            "repeats": repeats,
        },
        "results": rows,
        "skipped": skipped,
    }


def _one_run(problem, name, factory, warmup: int) -> dict:
    row = {
        "robot": problem.robot,
        "case": problem.case,
        "solver": name,
        "n": problem.n,
        "kind": "strict" if name in STRICT else "weighted",
    }
    try:
        solver = factory(problem)
    except SolverUnavailable as exc:
        return {**row, "status": "skipped", "reason": str(exc)}
    except Exception as exc:  # a broken peer cannot set up: skip it, keep the run going
        return {**row, "status": "skipped", "reason": f"set-up failed: {type(exc).__name__}: {exc}"}
    try:
        trace = run_closed_loop(problem, solver)
    except Exception as exc:  # a peer failing mid-run is a result, not a crash of the benchmark
        return {**row, "status": "failed", "reason": f"{type(exc).__name__}: {exc}"}
    return {**row, "status": "ok", **summarize(trace, warmup)}


def _least_disturbed(runs: list[dict]) -> dict:
    """The successful run with the lowest median step time (else the first run), with every repeat's median."""
    ok = [r for r in runs if r["status"] == "ok"]
    best = min(ok, key=lambda r: r["median_us"]) if ok else runs[0]
    return {**best, "repeat_medians_us": [r.get("median_us") for r in runs]}


def _add_ratios(best: dict[str, dict]) -> None:
    ref = best.get("aeroqp")
    ref_median = ref.get("median_us") if ref and ref["status"] == "ok" else None
    for row in best.values():
        row["ratio_to_aeroqp"] = row["median_us"] / ref_median if ref_median and row["status"] == "ok" else None


def format_table(rows: list[dict], title: str) -> str:
    """Fixed-width table of result rows: time (us), ratio to aeroqp, tracking (mm, mrad), violations."""
    head = (
        f"{'solver':<14} {'kind':<8} {'median us':>9} {'p99 us':>8} {'x aeroqp':>8} {'pos rms mm':>10} "
        f"{'pos max mm':>10} {'rot rms mrad':>12} {'rot max mrad':>12} {'lim viol':>8} {'viol max':>9} "
        f"{'vel viol':>8} {'at limit':>8}"
    )
    lines = [f"== {title}", head, "-" * len(head)]
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"{r['solver']:<14} {r['kind']:<8} {r['status']}: {r['reason']}")
            continue
        ratio = f"{r['ratio_to_aeroqp']:.2f}" if r["ratio_to_aeroqp"] is not None else "-"
        lines.append(
            f"{r['solver']:<14} {r['kind']:<8} {r['median_us']:>9.1f} {r['p99_us']:>8.1f} {ratio:>8} "
            f"{1e3 * r['ee_pos_rms_m']:>10.3f} {1e3 * r['ee_pos_max_m']:>10.3f} {1e3 * r['ee_rot_rms_rad']:>12.3f} "
            f"{1e3 * r['ee_rot_max_rad']:>12.3f} {r['limit_violations']:>8d} {r['limit_violation_max']:>9.1e} "
            f"{r['velocity_violations']:>8d} {100 * r['at_limit_fraction']:>7.0f}%"
        )
    return "\n".join(lines)


def _csv(value: str, known, what: str) -> list[str]:
    items = [v for v in value.split(",") if v]
    unknown = [v for v in items if v not in known]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown {what} {', '.join(unknown)}; known: {', '.join(known)}")
    return items


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m peers", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument(
        "--solvers",
        type=lambda s: _csv(s, SOLVERS, "solver"),
        default=list(SOLVERS),
        help=f"comma-separated subset of {', '.join(SOLVERS)} (default: all)",
    )
    p.add_argument(
        "--robots",
        type=lambda s: _csv(s, robots.ROBOTS, "robot"),
        default=list(robots.ROBOTS),
        help=f"comma-separated subset of {', '.join(robots.ROBOTS)} (default: all)",
    )
    p.add_argument(
        "--cases",
        type=lambda s: _csv(s, CASES, "case"),
        default=list(CASES),
        help="comma-separated subset of free, limits (default: both)",
    )
    p.add_argument("--steps", type=int, default=STEPS, help=f"closed-loop steps per run (default {STEPS})")
    p.add_argument("--repeats", type=int, default=1, help="runs per solver, the least disturbed is kept (default 1)")
    p.add_argument(
        "--json",
        type=Path,
        default=DEFAULT_JSON,
        metavar="FILE",
        help=f"write the results here (default {DEFAULT_JSON})",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    # Pink logs every out-of-limits configuration at WARNING on the root logger, inside its timed step; the
    # harness counts violations itself, so keep that I/O out of the measurement.
    logging.getLogger().setLevel(logging.ERROR)
    try:
        result = run_benchmark(args.solvers, args.robots, args.cases, args.steps, args.repeats)
    except ValueError as exc:
        raise SystemExit(f"python -m peers: {exc}") from exc
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2) + "\n")
    print(f"results written to {args.json}")
    return 0
