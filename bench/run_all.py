"""Runs every benchmark piece and writes one JSON: ``python bench/run_all.py --build-dir DIR --json FILE``.

A piece is a module in bench/ with ``run(build_dir) -> dict``; add its name to PIECES.
"""

from __future__ import annotations

import argparse
import importlib
import json
import platform
import sys
from pathlib import Path

PIECES: tuple[str, ...] = ("kinematics", "carma", "hqp", "girona_pipe", "seed000", "control", "grasp_planning")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default="build/dev", help="CMake build directory with the bench_* binaries")
    parser.add_argument("--json", default="out/bench.json", help="output file")
    parser.add_argument("--only", nargs="*", choices=PIECES, help="run only these pieces")
    args = parser.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).parent))
    results = {"machine": {"python": platform.python_version(), "processor": platform.processor()}}
    for name in args.only or PIECES:
        print(f"bench {name} ...", flush=True)
        results[name] = importlib.import_module(name).run(args.build_dir)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(results, indent=2) + "\n")
    print(f"results written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
