"""Shared parts of the benchmark scripts under bench/: timing a Python callable, the statistics of a list of
samples, and the command line every script has (``--json FILE``, ``--build-dir DIR``; the results are printed
as JSON). Times are measured here, never asserted in tests."""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np


def stats(samples: Sequence[float], unit: str = "") -> dict[str, float]:
    """Median, 99th percentile and minimum of ``samples`` and their count; ``unit`` suffixes the keys
    (``"_us"`` gives ``median_us``, ``p99_us``, ``min_us``)."""
    a = np.asarray(samples, dtype=float)
    return {
        f"median{unit}": float(np.median(a)),
        f"p99{unit}": float(np.percentile(a, 99)),
        f"min{unit}": float(a.min()),
        "runs": int(a.size),
    }


def time_us(fn: Callable[[], object], calls: int, warmup: int) -> dict[str, float]:
    """Wall time of ``fn()`` in microseconds over ``calls`` timed calls after ``warmup`` untimed ones."""
    for _ in range(warmup):
        fn()
    samples = np.empty(calls)
    for i in range(calls):
        t0 = time.perf_counter_ns()
        fn()
        samples[i] = (time.perf_counter_ns() - t0) / 1e3
    return stats(samples, "_us")


def cli(
    run: Callable[..., dict],
    description: str,
    argv: list[str] | None = None,
    add_arguments: Callable[[argparse.ArgumentParser], None] | None = None,
) -> int:
    """The command line of a benchmark script: parses ``--build-dir`` and ``--json`` (plus the script's own
    options from ``add_arguments``, passed to ``run`` by name), runs it, prints the JSON and writes it."""
    parser = argparse.ArgumentParser(description=description.splitlines()[0])
    parser.add_argument("--build-dir", default="build/dev", help="CMake build directory (default build/dev)")
    parser.add_argument("--json", default=None, metavar="FILE", help="also write the results here")
    if add_arguments is not None:
        add_arguments(parser)
    options = vars(parser.parse_args(argv))
    path = options.pop("json")
    text = json.dumps(run(**options), indent=2)
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(text + "\n")
    print(text)
    return 0
