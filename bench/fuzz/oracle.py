"""Shared pieces of the fuzz harness (see fuzz_bindings.py): the instrumented import of aeroqp, the
campaign statistics, the oracle around every API call and the decoding of fuzz bytes into arguments."""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from pathlib import Path

import atheris
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(Path(__file__).parent), str(ROOT / "tests" / "robustness")]

with atheris.instrument_imports(include=["aeroqp"]):
    from aeroqp import models
    from aeroqp.errors import AeroqpError

from robust_strategies import EXPECTED_ERROR  # noqa: E402

ROBOTS = [models.load(name) for name in sorted(models.available())]
TOKENS = b"nan inf -inf 1e400 -1 -2 0 1e-320 99999999999999999999 abc joint frame fixed prismatic revolute".split()
TOKENS += [b"", b" ", b"\n", b'"', b"<", b">", b"/>", b"#", b"</joint>", b"<link name='x'/>", b"\x00", b"\xff"]
DTYPES = [np.float32, np.float16, np.int64, np.uint8, np.complex128, np.bool_, object]


SLOW_CALL_SECONDS = 0.5  # a kernel call on these small sizes takes microseconds: far slower is a finding


class Stats:
    """Counters of the campaign and its findings (signature -> first example)."""

    def __init__(self) -> None:
        self.calls: dict[str, int] = {}
        self.raised: dict[str, int] = {}
        self.seconds: dict[str, float] = {}
        self.call_start = 0.0
        self.findings: dict[str, dict] = {}
        self.inputs = 0
        self.start = time.monotonic()
        self.last_flush = 0.0
        self.limit = int(os.environ.get("AEROQP_FUZZ_CALLS", "1000000"))
        self.stats_path = os.environ.get("AEROQP_FUZZ_STATS")
        self.findings_dir = Path(os.environ.get("AEROQP_FUZZ_FINDINGS", "out/fuzz/findings"))
        self.reraise = os.environ.get("AEROQP_FUZZ_RAISE") == "1"
        self.current_input = b""

    @property
    def total_calls(self) -> int:
        return sum(self.calls.values())

    def finding(self, target: str, kind: str, detail: str) -> None:
        signature = f"{target}: {kind}: {detail[:160]}"
        if self.reraise:
            raise AssertionError(signature)
        entry = self.findings.setdefault(signature, {"target": target, "kind": kind, "detail": detail, "count": 0})
        entry["count"] += 1
        if entry["count"] == 1:
            self.findings_dir.mkdir(parents=True, exist_ok=True)
            name = hashlib.sha1(signature.encode()).hexdigest()[:12] + ".bin"
            (self.findings_dir / name).write_bytes(self.current_input)
            entry["reproducer"] = str(self.findings_dir / name)

    def flush(self, final: bool = False) -> None:
        now = time.monotonic()
        if not final and now - self.last_flush < 5.0:
            return
        self.last_flush = now
        if self.stats_path:
            report = {
                "inputs": self.inputs,
                "calls": self.total_calls,
                "calls_by_api": dict(sorted(self.calls.items())),
                "typed_errors_by_api": dict(sorted(self.raised.items())),
                "seconds_by_api": {k: round(v, 2) for k, v in sorted(self.seconds.items())},
                "seconds": round(now - self.start, 1),
                "finished": final,
                "findings": list(self.findings.values()),
            }
            tmp = Path(self.stats_path + ".tmp")
            tmp.write_text(json.dumps(report, indent=1))
            tmp.replace(self.stats_path)


STATS = Stats()


def call(target: str, api: str, fn, *args, bad: dict[str, str] | None = None, core: bool = False):
    try:
        return _call(target, api, fn, *args, bad=bad, core=core)
    finally:
        elapsed = time.perf_counter() - STATS.call_start
        STATS.seconds[api] = STATS.seconds.get(api, 0.0) + elapsed
        if elapsed > SLOW_CALL_SECONDS:
            STATS.finding(target, "slow call", f"{api}: more than {SLOW_CALL_SECONDS} s")


def _call(target: str, api: str, fn, *args, bad: dict[str, str] | None = None, core: bool = False):
    """Calls ``fn(*args)`` under the oracle; returns its result or None when it raised.

    ``bad``: argument name -> problem ("dtype", "shape", "nonfinite") the classifier found; an empty dict
    means every argument is valid; None means the validity of the arguments is not predicted.
    """
    STATS.calls[api] = STATS.calls.get(api, 0) + 1
    STATS.call_start = time.perf_counter()
    try:
        out = fn(*args)
    except AeroqpError as exc:
        STATS.raised[api] = STATS.raised.get(api, 0) + 1
        message = str(exc)
        if bad == {} and not message.startswith("zeta: forward kinematics out of range"):
            STATS.finding(target, "valid input raised", f"{api}: {type(exc).__name__}: {message}")
        elif bad:
            named = [name for name in bad if name in message]
            if not named:
                STATS.finding(target, "error names no bad argument", f"{api}: {type(exc).__name__}: {message}")
            elif len(bad) == 1 and not isinstance(exc, EXPECTED_ERROR[bad[named[0]]]):
                STATS.finding(target, "wrong error class", f"{api}: {type(exc).__name__}: {message}")
        return None
    except TypeError as exc:
        if core and "incompatible function arguments" in str(exc):
            return None
        STATS.finding(target, "untyped exception", f"{api}: TypeError: {str(exc).splitlines()[0]}")
        return None
    except Exception as exc:  # noqa: BLE001 - any other exception is what the campaign looks for
        STATS.finding(target, "untyped exception", f"{api}: {type(exc).__name__}: {str(exc).splitlines()[:1]}")
        return None
    if bad:
        STATS.finding(target, "bad input accepted", f"{api}: problems {bad}")
    for a in out if isinstance(out, tuple) else (out,):
        if isinstance(a, np.ndarray) and a.dtype.kind == "f" and not np.isfinite(a).all():
            STATS.finding(target, "non-finite output", f"{api}: {a.shape}")
    return out


# ---- input decoding ------------------------------------------------------------------------------------
def rarely(fdp: atheris.FuzzedDataProvider, one_in: int = 8) -> bool:
    """True about once in ``one_in`` draws, False once the input is exhausted (so that the short inputs of
    an early corpus decode to valid calls and the fuzzer reaches the code behind the argument checks)."""
    return fdp.ConsumeIntInRange(0, one_in - 1) == one_in - 1


def consume_array(fdp: atheris.FuzzedDataProvider, shape: tuple[int, ...]) -> object:
    """An argument meant to be a float array of ``shape``: usually right, sometimes reshaped, of another
    dtype, in another layout or not an array at all; values are arbitrary doubles."""
    if rarely(fdp, 16):
        return fdp.PickValueInList([None, "abc", 1.5, [1, [2]], {"a": 1}])
    if rarely(fdp):
        shape = tuple(fdp.ConsumeIntInRange(0, 12) for _ in range(fdp.ConsumeIntInRange(0, 3)))
    size = int(np.prod(shape))
    mode = fdp.ConsumeIntInRange(0, 3)
    if mode == 3:  # arbitrary doubles (NaN, Inf, denormals, huge)
        values = [fdp.ConsumeFloat() for _ in range(size)]
    elif mode == 0:  # moderate values
        values = [fdp.ConsumeFloatInRange(-10.0, 10.0) for _ in range(size)]
    else:
        values = [fdp.ConsumeRegularFloat() if fdp.ConsumeBool() else 0.0 for _ in range(size)]
    arr = np.array(values, dtype=np.float64).reshape(shape)
    dtype = fdp.PickValueInList(DTYPES) if rarely(fdp, 3) else np.float64
    with np.errstate(all="ignore"):
        if np.issubdtype(dtype, np.integer):
            info = np.iinfo(dtype)
            arr = np.clip(np.nan_to_num(arr), info.min // 2, info.max // 2).astype(dtype)
        else:
            arr = arr.astype(dtype)
    layout = fdp.ConsumeIntInRange(0, 5)
    if layout == 1:
        return np.asfortranarray(arr)
    if layout == 2 and arr.ndim:
        wide = np.zeros((2 * arr.shape[0], *arr.shape[1:]), dtype=arr.dtype)
        wide[::2] = arr
        return wide[::2]
    if layout == 3 and arr.ndim:
        return arr[::-1].copy()[::-1]
    if layout == 4:
        return arr.tolist()
    return arr


def consume_text_edits(fdp: atheris.FuzzedDataProvider, text: bytes) -> bytes:
    """``text`` after a few byte-level edits (delete, insert a token or raw bytes, truncate, duplicate)."""
    for _ in range(fdp.ConsumeIntInRange(0, 6)):
        op = fdp.ConsumeIntInRange(0, 4)
        at = fdp.ConsumeIntInRange(0, len(text))
        if op == 0:
            text = text[:at] + text[at + fdp.ConsumeIntInRange(1, 64) :]
        elif op == 1:
            text = text[:at] + fdp.PickValueInList(TOKENS) + text[at:]
        elif op == 2:
            text = text[:at] + fdp.ConsumeBytes(fdp.ConsumeIntInRange(1, 16)) + text[at:]
        elif op == 3:
            text = text[:at]
        else:
            text = text[:at] + text[at : at + fdp.ConsumeIntInRange(1, 200)] + text[at:]
    return text
