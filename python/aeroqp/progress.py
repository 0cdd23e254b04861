"""Progress bars for anything that runs longer than a second (scenario loops, batches, benchmarks)."""

from __future__ import annotations

import sys

from tqdm import tqdm


def bar(total: int, desc: str, unit: str = "step") -> tqdm:
    """A tqdm bar of ``total`` units on stderr, shown only when stderr is a terminal (silent in logs and tests).

    Use as ``with bar(n, "girona-pipe") as b: ... b.update()``; the bar is removed when it closes.
    """
    return tqdm(total=total, desc=desc, unit=unit, leave=False, disable=not sys.stderr.isatty())
