"""Batch runs of scenarios: randomized trials and sweeps on a local process pool or a Dask cluster.

Each trial is ``scenarios.run(name, seed=seed, duration=duration, **options)`` reduced to its metrics; the
trial seeds are ``seed, seed + 1, ...``. Results come back ordered by seed, so a batch gives identical
numbers whichever executor ran it (local pool, in-process, or Dask).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from aeroqp import progress, scenarios


def trial_metrics(name: str, seed: int, duration: float | None, options: dict[str, Any]) -> dict[str, Any]:
    """Run one trial of scenario ``name`` and return its metrics (picklable, for worker processes)."""
    with progress.silenced():  # the batch's own bar counts the trials
        return dict(scenarios.run(name, seed=seed, duration=duration, **options).metrics)


def run_trials(
    name: str,
    trials: int,
    *,
    seed: int = 0,
    duration: float | None = None,
    options: dict[str, Any] | None = None,
    workers: int | None = None,
    dask_address: str | None = None,
) -> list[dict[str, Any]]:
    """Run ``trials`` trials of scenario ``name`` with seeds ``seed .. seed + trials - 1``.

    workers: local processes (default: CPU count; 1 runs in this process). dask_address: the scheduler
    of a Dask distributed cluster (``tcp://host:8786``); when given, trials run there instead.
    Returns the per-trial metrics, ordered by seed.
    """
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    scenarios.get(name)
    opts = dict(options or {})
    seeds = [seed + i for i in range(trials)]
    args = ([name] * trials, seeds, [duration] * trials, [opts] * trials)
    bar = progress.bar(trials, name, unit="trial")
    results: list[dict[str, Any]] = []

    def collect(values) -> None:
        for value in values:
            results.append(value)
            bar.update(1)

    try:
        if dask_address is not None:
            from dask.distributed import Client, as_completed

            with Client(dask_address) as client:
                futures = client.map(trial_metrics, *args, pure=False)
                for _ in as_completed(futures):
                    bar.update(1)
                results = client.gather(futures)
        elif (workers or os.cpu_count() or 1) <= 1 or trials == 1:
            collect(trial_metrics(*a) for a in zip(*args, strict=True))
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                collect(pool.map(trial_metrics, *args))
    finally:
        bar.close()
    return results


def summarize(per_trial: Sequence[dict[str, Any]], success_metric: str | None = None) -> dict[str, Any]:
    """Aggregate per-trial metrics: booleans -> ``<key>_rate``; numbers -> ``<key>_mean/_min/_max``.

    success_metric: the scenario's boolean success flag (:attr:`scenarios.ScenarioSpec.success_metric`); its
    rate is also reported as ``success_rate``, and the rate of a boolean ``<success_metric><suffix>`` (a
    variant, e.g. ``grasp_success_no_compensation``) as ``success_rate<suffix>``.
    """
    summary: dict[str, Any] = {"trials": len(per_trial)}
    keys = list(per_trial[0]) if per_trial else []
    for key in keys:
        values = [t[key] for t in per_trial if key in t]
        if all(isinstance(v, bool) for v in values):
            summary[f"{key}_rate"] = sum(values) / len(values)
            if success_metric is not None and (key == success_metric or key.startswith(f"{success_metric}_")):
                summary[f"success_rate{key[len(success_metric):]}"] = summary[f"{key}_rate"]
        elif all(isinstance(v, int | float) for v in values):
            finite = [float(v) for v in values if math.isfinite(float(v))]
            if finite:
                summary[f"{key}_mean"] = sum(finite) / len(finite)
                summary[f"{key}_min"] = min(finite)
                summary[f"{key}_max"] = max(finite)
    return summary
