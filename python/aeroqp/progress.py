"""Progress bars for anything that runs longer than a second (scenario loops, batches, benchmarks)."""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from tqdm import tqdm

_silenced = 0
"""Depth of :func:`silenced` blocks in this process: bars made inside one are never shown."""


@contextmanager
def silenced() -> Iterator[None]:
    """No bar is shown inside the block (batch workers: the batch shows one bar for all the trials)."""
    global _silenced
    _silenced += 1
    try:
        yield
    finally:
        _silenced -= 1


def bar(total: int | None, desc: str, unit: str = "step") -> tqdm:
    """A tqdm bar of ``total`` units (None: a counter) on stderr, shown only when stderr is a terminal (silent
    in logs and tests).

    Use as ``with bar(n, "girona-pipe") as b: ... b.update()``; the bar is removed when it closes.
    """
    return tqdm(total=total, desc=desc, unit=unit, leave=False, disable=_silenced > 0 or not sys.stderr.isatty())


def steps(n: int, desc: str, unit: str = "step") -> Iterator[int]:
    """``range(n)`` counted on a :func:`bar`; the bar closes when the loop ends or is left early."""
    with bar(n, desc, unit) as shown:
        for k in range(n):
            yield k
            shown.update()


REFRESH_S = 0.25
"""Redraw period of a :func:`working` bar (s)."""


@contextmanager
def working(desc: str) -> Iterator[None]:
    """A bar for one call that cannot count its progress but may run for seconds (drawing a figure): it
    shows ``desc`` and the elapsed time, redrawn every REFRESH_S by a thread that sleeps in between. Shown
    under the same conditions as :func:`bar` (no thread otherwise); removed when the block ends."""
    shown = tqdm(total=None, desc=desc, bar_format="{desc}: {elapsed}", leave=False,
                 disable=_silenced > 0 or not sys.stderr.isatty())
    done = threading.Event()
    ticker = None
    if not shown.disable:

        def tick() -> None:
            while not done.wait(REFRESH_S):
                shown.refresh()

        ticker = threading.Thread(target=tick, name=f"progress: {desc}", daemon=True)
        ticker.start()
    try:
        yield
    finally:
        done.set()
        if ticker is not None:
            ticker.join()
        shown.close()
