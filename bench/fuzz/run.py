"""The fuzz campaign of ``make fuzz``: the atheris harness (fuzz_bindings.py) for at least ``--calls`` API
calls, then the property tests of tests/robustness under the hypothesis "fuzz" profile; writes
``<out>/report.json`` and ``<out>/report.md`` (what ran, how many calls per API, what was found).

    python bench/fuzz/run.py --calls 1000000 --out out/fuzz [--examples 3000] [--no-hypothesis] [--seed N]

``--seed`` fixes libFuzzer's mutation seed (default 0: a new one each run): the test suite's short campaign
uses a fixed one, so it repeats the same inputs and cannot fail at random; exploring is ``make fuzz``'s job.

The harness runs in a child process (niced): a crash there (a signal) is a finding too, its input saved by
libFuzzer as ``<out>/crash-*``. Findings are replayable: ``AEROQP_FUZZ_RAISE=1 python
bench/fuzz/fuzz_bindings.py <reproducer>``.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def run_atheris(calls: int, out: Path, max_seconds: int, mutation_seed: int = 0) -> dict:
    """Runs the harness until ``calls`` API calls (or ``max_seconds``); returns its statistics.
    ``mutation_seed`` is libFuzzer's: 0 draws a new one each run (exploration), another value repeats a run."""
    corpus = out / "corpus"
    corpus.mkdir(parents=True, exist_ok=True)
    seeds = random.Random(0)  # long random seed inputs: decoded, they reach every target's later arguments
    for i in range(16):
        seed = corpus / f"seed-{i:02d}"
        if not seed.exists():
            seed.write_bytes(seeds.randbytes(64 << (i % 6)))
    stats_path = out / "atheris_stats.json"
    stats_path.unlink(missing_ok=True)
    env = dict(
        os.environ,
        AEROQP_FUZZ_CALLS=str(calls),
        AEROQP_FUZZ_STATS=str(stats_path),
        AEROQP_FUZZ_FINDINGS=str(out / "findings"),
    )
    cmd = [
        "nice",
        "-n",
        "10",
        sys.executable,
        str(HERE / "fuzz_bindings.py"),
        str(corpus),
        "-max_len=4096",
        "-rss_limit_mb=4096",
        f"-max_total_time={max_seconds}",
        f"-seed={mutation_seed}",
        f"-artifact_prefix={out}/",
    ]
    log = out / "atheris.log"
    start = time.monotonic()
    with log.open("w") as fh:
        rc = subprocess.call(cmd, stdout=fh, stderr=subprocess.STDOUT, env=env, cwd=ROOT)
    stats = json.loads(stats_path.read_text()) if stats_path.exists() else {"calls": 0, "findings": []}
    stats["wall_seconds"] = round(time.monotonic() - start, 1)
    stats["exit_code"] = rc
    stats["log"] = str(log)
    crashes = sorted(str(p) for p in out.glob("crash-*")) + sorted(str(p) for p in out.glob("oom-*"))
    if rc != 0 or crashes:
        tail = [ln for ln in log.read_text(errors="replace").splitlines() if not ln.startswith(("Error:", "  "))]
        stats["findings"].append(
            {"target": "process", "kind": "crash", "detail": "\n".join(tail[-15:]), "count": 1, "reproducer": crashes}
        )
    coverage = re.findall(r"cov: (\d+) ft: (\d+) corp: (\d+)", log.read_text(errors="replace"))
    if coverage:
        stats["coverage"] = dict(zip(("edges", "features", "corpus"), map(int, coverage[-1]), strict=True))
    return stats


def run_hypothesis(examples: int) -> dict:
    """tests/robustness under the hypothesis "fuzz" profile with ``examples`` examples per property."""
    env = dict(os.environ, AEROQP_HYPOTHESIS_PROFILE="fuzz", AEROQP_FUZZ_EXAMPLES=str(examples))
    cmd = ["nice", "-n", "10", sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/robustness"]
    start = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    lines = [ln for ln in proc.stdout.splitlines() if ln.strip()]
    return {
        "examples_per_property": examples,
        "exit_code": proc.returncode,
        "summary": lines[-1] if lines else "",
        "failures": [ln for ln in lines if ln.startswith("FAILED")],
        "wall_seconds": round(time.monotonic() - start, 1),
    }


def markdown(report: dict) -> str:
    a = report["atheris"]
    out = [
        "# aeroqp fuzz campaign",
        "",
        f"atheris (libFuzzer, coverage of aeroqp's Python code): **{a['calls']} API calls** from {a.get('inputs', 0)} "
        f"inputs in {a['wall_seconds']} s, exit code {a['exit_code']}, coverage {a.get('coverage', {})}.",
        "",
        "| API | calls | typed errors raised |",
        "| --- | ---: | ---: |",
    ]
    for api, n in a.get("calls_by_api", {}).items():
        out.append(f"| `{api}` | {n} | {a.get('typed_errors_by_api', {}).get(api, 0)} |")
    out += ["", f"## Findings ({len(a['findings'])})", ""]
    if not a["findings"]:
        out.append(
            "None: every exception was a typed aeroqp error naming a bad argument, no NaN/Inf was "
            "returned, no valid input was refused, nothing crashed."
        )
    for f in a["findings"]:
        out.append(
            f"- **{f['target']} / {f['kind']}** (x{f['count']}): `{f['detail'][:400]}` — reproducer "
            f"`{f.get('reproducer')}`"
        )
    h = report.get("hypothesis")
    if h:
        out += [
            "",
            "## Hypothesis properties (profile fuzz)",
            "",
            f"{h['examples_per_property']} examples per property: `{h['summary']}` ({h['wall_seconds']} s).",
        ]
        out += [f"- {line}" for line in h["failures"]]
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=1_000_000, help="API calls of the atheris campaign")
    parser.add_argument("--max-seconds", type=int, default=3600, help="time cap of the atheris campaign")
    parser.add_argument("--seed", type=int, default=0, help="libFuzzer mutation seed (0: a new one each run)")
    parser.add_argument("--examples", type=int, default=3000, help="hypothesis examples per property")
    parser.add_argument("--no-hypothesis", action="store_true", help="skip the hypothesis run")
    parser.add_argument("--out", default="out/fuzz", help="output directory")
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    print(f"fuzz: atheris campaign, {args.calls} calls ...", flush=True)
    report = {"atheris": run_atheris(args.calls, out, args.max_seconds, args.seed)}
    if not args.no_hypothesis:
        print(f"fuzz: hypothesis properties, {args.examples} examples each ...", flush=True)
        report["hypothesis"] = run_hypothesis(args.examples)
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    (out / "report.md").write_text(markdown(report))
    print(markdown(report))
    failed = report["atheris"]["findings"] or report["atheris"]["calls"] < args.calls
    failed = failed or report.get("hypothesis", {}).get("exit_code", 0) != 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
