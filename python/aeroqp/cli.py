"""The ``aeroqp`` command line: ``aeroqp list``, ``aeroqp scenario NAME``, ``aeroqp demo``, ``aeroqp bench``."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

from tqdm import tqdm

from aeroqp import batch, progress, scenarios
from aeroqp.errors import AeroqpError


def _to_jsonable(obj):
    import numpy as np

    if isinstance(obj, dict):
        return {k: _to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_to_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return obj


def _print_summary(name: str, metrics: dict) -> None:
    width = max((len(k) for k in metrics), default=0)
    print(f"scenario {name}")
    for key, value in metrics.items():
        shown = f"{value:.6g}" if isinstance(value, float) else str(value)
        print(f"  {key:<{width}}  {shown}")


def _run_scenario(name: str, args: argparse.Namespace, extra: list[str]) -> int:
    spec = scenarios.get(name)
    options = {}
    for flag in extra:
        key = flag.lstrip("-").replace("-", "_")
        if not flag.startswith("--") or flag[2:] not in spec.options:
            known = ", ".join(f"--{o}" for o in spec.options) or "(none)"
            raise SystemExit(f"aeroqp: scenario {name!r} has no option {flag!r}; its options: {known}")
        options[key] = True
    if args.trials is not None:
        return _run_batch(name, args, options)
    result = spec.run(seed=args.seed, duration=args.duration, **options)
    _print_summary(name, result.metrics)
    _write_json(args.json, result.metrics)
    if args.plot:
        if result.plot is None:
            raise SystemExit(f"aeroqp: scenario {name!r} has no figure")
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        with progress.working(f"{name} figure"):  # matplotlib's layout and rendering take seconds
            result.plot(args.plot)
        print(f"figure written to {args.plot}")
    return 0


def _write_json(path: str | None, payload: dict) -> None:
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(_to_jsonable(payload), indent=2) + "\n")


def _run_batch(name: str, args: argparse.Namespace, options: dict) -> int:
    if args.plot:
        raise SystemExit("aeroqp: --plot draws one run; drop it with --trials")
    per_trial = batch.run_trials(
        name,
        args.trials,
        seed=args.seed,
        duration=args.duration,
        options=options,
        workers=args.workers,
        dask_address=args.dask,
    )
    summary = batch.summarize(per_trial, scenarios.get(name).success_metric)
    _print_summary(f"{name} ({args.trials} trials, seeds {args.seed}..{args.seed + args.trials - 1})", summary)
    _write_json(args.json, {**summary, "per_trial": per_trial})
    return 0


def _add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", metavar="FILE", help="write the scenario metrics as JSON")
    p.add_argument("--plot", metavar="FILE", help="write the scenario figure as PNG")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--duration", type=float, default=None, metavar="S", help="simulated time in seconds")
    p.add_argument("--trials", type=int, default=None, metavar="N", help="run N randomized trials (seeds SEED..)")
    p.add_argument("--workers", type=int, default=None, metavar="W", help="local worker processes for --trials")
    p.add_argument("--dask", default=None, metavar="ADDRESS", help="run --trials on this Dask scheduler")


def _positive_int(value: str) -> int:
    try:
        number = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value!r}") from None
    if number < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {number}")
    return number


def _names(known) -> Callable[[str], list[str]]:
    """Argument type: a comma-separated subset of ``known``."""

    def parse(value: str) -> list[str]:
        items = [v for v in value.split(",") if v]
        unknown = [v for v in items if v not in known]
        if unknown or not items:
            raise argparse.ArgumentTypeError(f"unknown {', '.join(unknown) or 'empty list'}; known: {', '.join(known)}")
        return items

    return parse


def _add_bench_options(p: argparse.ArgumentParser) -> None:
    from aeroqp.benchmarks import problem, robots, solvers

    p.add_argument("--peers", action="store_true", help="also run every peer library importable here (Pink, ...)")
    p.add_argument("--json", metavar="FILE", help="write the results (meta, one row per run, skipped) as JSON")
    p.add_argument(
        "--solvers",
        type=_names(solvers.SOLVERS),
        default=None,
        help=f"comma-separated subset of {', '.join(solvers.SOLVERS)} (default: aeroqp; all with --peers)",
    )
    p.add_argument(
        "--robots",
        type=_names(robots.ROBOTS),
        default=list(robots.ROBOTS),
        help=f"comma-separated subset of {', '.join(robots.ROBOTS)} (default: all)",
    )
    p.add_argument(
        "--cases",
        type=_names(problem.CASES),
        default=list(problem.CASES),
        help=f"comma-separated subset of {', '.join(problem.CASES)} (default: both)",
    )
    p.add_argument(
        "--steps",
        type=_positive_int,
        default=problem.STEPS,
        metavar="N",
        help=f"closed-loop steps per run, dt = {problem.DT_S} s (default {problem.STEPS})",
    )
    p.add_argument(
        "--warmup",
        type=int,
        default=None,
        metavar="W",
        help="first steps left out of the timing (default: 100, or a fifth of a shorter run)",
    )
    p.add_argument(
        "--repeats",
        type=_positive_int,
        default=1,
        metavar="R",
        help="runs per solver, interleaved; the least disturbed (lowest median) is kept (default 1)",
    )


def _run_bench(args: argparse.Namespace) -> int:
    from aeroqp.benchmarks import harness, run, solvers

    if args.peers and args.solvers is not None:
        raise SystemExit("aeroqp bench: give either --peers (every solver) or --solvers, not both")
    names = args.solvers or (list(solvers.SOLVERS) if args.peers else ["aeroqp"])
    warmup = min(harness.WARMUP_STEPS, args.steps // 5) if args.warmup is None else args.warmup
    result = run.run_benchmark(names, args.robots, args.cases, args.steps, args.repeats, warmup, log=tqdm.write)
    load = result["meta"]["load_average_after"]
    print(run.summary_table(result["results"]))
    for skip in result["skipped"]:
        print(f"skipped {skip['solver']}: {skip['reason']}")
    if result["skipped"]:
        print("peers install with pip install 'aeroqp[peers]' (in a venv of its own: placo needs pin 3.8, "
              "see bench/peers/README.md or make bench-peers)")
    if load is not None:
        print(f"load average (1, 5, 15 min) after the run: {', '.join(f'{x:.2f}' for x in load)}")
    _write_json(args.json, result)
    if args.json:
        print(f"results written to {args.json}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``aeroqp`` and its subcommands (list, scenario, demo, bench)."""
    parser = argparse.ArgumentParser(prog="aeroqp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the scenarios with one-line descriptions")
    p = sub.add_parser("scenario", help="run a closed-loop scenario (scenario options follow its name)")
    p.add_argument("name", help="scenario name (see `aeroqp list`)")
    _add_run_options(p)
    p = sub.add_parser("demo", help="run the headline scenario and write its figure")
    _add_run_options(p)
    p = sub.add_parser(
        "bench",
        help="time the control step on the three robots (free and limit-active), optionally against peers",
        description="Closed-loop benchmark of aeroqp's one-call control step (kinematics, tasks, strict HQP) "
        "on GIRONA500, ARCAS and the seed 001 octocopter, in free space and with active joint limits: median "
        "and p99 step time after warm-up, tracking errors, limit violations. --peers adds Pink, mink, PlaCo, "
        "DAQP-hierarchical and EmbodiK where importable (pip install aeroqp[peers]).",
    )
    _add_bench_options(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the command line on ``argv`` (default sys.argv[1:]); returns the exit status (2 on aeroqp errors)."""
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra and args.command not in ("scenario", "demo"):
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        if args.command == "list":
            for name, spec in scenarios.available().items():
                print(f"{name:<18} {spec.description}")
            return 0
        if args.command == "scenario":
            return _run_scenario(args.name, args, extra)
        if args.command == "demo":
            if scenarios.HEADLINE is None:
                raise SystemExit("aeroqp: no headline scenario registered")
            return _run_scenario(scenarios.HEADLINE, args, extra)
        if args.command == "bench":
            return _run_bench(args)
    except AeroqpError as exc:
        print(f"aeroqp: {exc}", file=sys.stderr)
        return 2
    return 0
