"""Runs benchmark solvers on the benchmark problems: one table per (robot, case), one JSON-ready result.

``aeroqp bench`` runs aeroqp alone, ``aeroqp bench --peers`` every solver of :data:`SOLVERS` whose library
imports (the others are skipped with the reason). See bench/peers/README.md for the problems and the results.
"""

from __future__ import annotations

import logging
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from importlib import metadata

from aeroqp import progress
from aeroqp.errors import BoundsError

from . import robots
from .harness import WARMUP_STEPS, SolverUnavailable, run_closed_loop, summarize
from .problem import DT_S, STEPS
from .solvers import STRICT, load

PACKAGES: tuple[str, ...] = (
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
"""Distributions whose versions go into ``meta.packages`` of the result (None when not installed)."""


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def _load_average() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):  # not every platform has a load average
        return None


def run_benchmark(
    solvers: Sequence[str],
    robot_names: Sequence[str],
    cases: Sequence[str],
    steps: int = STEPS,
    repeats: int = 1,
    warmup: int = WARMUP_STEPS,
    log: Callable[[str], None] = print,
) -> dict:
    """Runs every (robot, case, solver) ``repeats`` times, interleaving solvers within each repeat.

    ``steps`` closed-loop steps per run (dt = DT_S s), the first ``warmup`` left out of the timing. Timing of
    a (robot, case, solver) is the repeat with the lowest median (the least disturbed by other load on the
    machine); tracking and limit metrics are deterministic and come from the same repeat. ``log`` receives
    skip notices and one table per (robot, case). Pink's per-step warnings are silenced during the runs.
    Returns the JSON-ready result: ``meta`` (versions, load average before and after), ``results`` (one row
    per run, times in us) and ``skipped``. Raises BoundsError for ``warmup``/``repeats`` out of range and
    UnknownNameError for an unknown solver, robot or case.
    """
    if not 0 <= warmup < steps:
        raise BoundsError(f"warmup: expected 0 <= warmup < steps = {steps}, got {warmup}")
    if repeats < 1:
        raise BoundsError(f"repeats: expected >= 1, got {repeats}")
    problems = [robots.problem(robot, case, steps) for robot in robot_names for case in cases]
    factories, skipped = {}, []
    for name in solvers:
        try:
            factories[name] = load(name)
        except SolverUnavailable as exc:
            skipped.append({"solver": name, "reason": str(exc)})
            log(f"skipping {name}: {exc}")
    load_before = _load_average()
    rows = []
    # Pink logs every out-of-limits configuration at WARNING on the root logger, inside its timed step; the
    # harness counts violations itself, so keep that I/O out of the measurement.
    root = logging.getLogger()
    level = root.level
    root.setLevel(logging.ERROR)
    bar = progress.bar(len(problems) * repeats * len(factories), "bench", unit="run")
    try:
        for problem in problems:
            runs: dict[str, list[dict]] = {name: [] for name in factories}
            for _ in range(repeats):
                for name, factory in factories.items():
                    bar.set_postfix_str(f"{problem.robot}/{problem.case} {name}", refresh=False)
                    runs[name].append(_one_run(problem, name, factory, warmup))
                    bar.update(1)
            best = {name: _least_disturbed(rs) for name, rs in runs.items()}
            _add_ratios(best)
            rows.extend(best.values())
            log(format_table(list(best.values()), title=f"{problem.robot} / {problem.case}"))
    finally:
        bar.close()
        root.setLevel(level)
    return {
        "meta": {
            "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "python": sys.version.split()[0],
            "machine": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "packages": _versions(),
            "load_average_before": load_before,
            "load_average_after": _load_average(),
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


def summary_table(rows: Sequence[dict], markdown: bool = False) -> str:
    """One line per solver, one column per (robot, case): median / p99 step time (us) and median ratio to aeroqp.

    ``markdown`` gives a GitHub table (the form of bench/peers/README.md), else fixed-width text.
    """
    problems = list(dict.fromkeys(f"{r['robot']} {r['case']}" for r in rows))
    solvers = list(dict.fromkeys(r["solver"] for r in rows))
    cells = {(r["solver"], f"{r['robot']} {r['case']}"): r for r in rows}

    def cell(solver: str, key: str) -> str:
        r = cells.get((solver, key))
        if r is None:
            return "-"
        if r["status"] != "ok":
            return r["status"]
        ratio = f" ({r['ratio_to_aeroqp']:.2f})" if r["ratio_to_aeroqp"] is not None else ""
        return f"{r['median_us']:.1f} / {r['p99_us']:.0f}{ratio}"

    table = [["solver", *problems]] + [[s, *(cell(s, key) for key in problems)] for s in solvers]
    if markdown:
        lines = ["| " + " | ".join(table[0]) + " |", "| " + " | ".join("---" for _ in table[0]) + " |"]
        return "\n".join(lines + ["| " + " | ".join(row) + " |" for row in table[1:]])
    widths = [max(len(row[c]) for row in table) for c in range(len(table[0]))]
    text = ["  ".join(v.ljust(w) for v, w in zip(row, widths, strict=True)).rstrip() for row in table]
    legend = "(median / p99 step time, us; x aeroqp in parentheses)"
    return "\n".join([text[0], "-" * len(text[0]), *text[1:], legend])
