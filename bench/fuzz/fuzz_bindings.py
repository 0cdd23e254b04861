"""Coverage-guided fuzzing (atheris / libFuzzer) of aeroqp's public Python API and the _core bindings.

Each input is decoded by a FuzzedDataProvider into one target's calls:

- ``kinematics``: VehicleManipulator pose / Jacobian methods and the _core hot path (forward_kinematics,
  frame_jacobian, frame_jacobian_body_twist, split_columns) with arbitrary zeta values (any double, NaN,
  Inf), dtypes, shapes, memory layouts, frame names and indices, output arrays;
- ``dh``: VehicleManipulator.from_dh with arbitrary tables, joint types and limits;
- ``urdf``: from_urdf_string on byte-level edits of the shipped models' URDF text;
- ``chain``: _core.chain_from_string (the C++ aeroqp-chain parser) on edits of a model's chain text;
- ``hqp`` (when aeroqp.HQP exists): hierarchies of random equality / inequality levels (see hqp_target).

The oracle (a finding when violated): every exception is an aeroqp.errors.AeroqpError (pybind11's
"incompatible function arguments" TypeError is allowed for _core calls given a wrong Python type); a bad
argument the tests' classifier recognises raises the expected typed error naming it; no returned array
holds NaN or Inf; a valid argument never raises. Findings are recorded (not raised) so the campaign goes
on; each distinct one is saved as a reproducer input. A crash (signal) ends the process: libFuzzer writes
the input as ``crash-*`` under the artifact prefix.

Environment: AEROQP_FUZZ_CALLS (stop after this many API calls), AEROQP_FUZZ_STATS (JSON file written
every few seconds and at the end), AEROQP_FUZZ_FINDINGS (directory for reproducers), AEROQP_FUZZ_RAISE=1
(re-raise the first finding: replay a reproducer with ``python fuzz_bindings.py <file>``).
Run through ``bench/fuzz/run.py`` (``make fuzz``).
"""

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
    import aeroqp
    from aeroqp import _core, models
    from aeroqp.errors import AeroqpError

from robust_strategies import EXPECTED_ERROR, classify  # noqa: E402

ROBOTS = [models.load(name) for name in sorted(models.available())]
URDF_TEXTS = [models.module(name).urdf() for name in ("girona500", "arcas", "carma")]
CHAIN_TEXTS = [_core.chain_to_string(r.core_model) for r in ROBOTS]
TOKENS = b"nan inf -inf 1e400 -1 -2 0 1e-320 99999999999999999999 abc joint frame fixed prismatic revolute".split()
TOKENS += [b"", b" ", b"\n", b'"', b"<", b">", b"/>", b"#", b"</joint>", b"<link name='x'/>", b"\x00", b"\xff"]
DTYPES = [np.float32, np.float16, np.int64, np.uint8, np.complex128, np.bool_, object]


class Stats:
    """Counters of the campaign and its findings (signature -> first example)."""

    def __init__(self) -> None:
        self.calls: dict[str, int] = {}
        self.raised: dict[str, int] = {}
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
                "seconds": round(now - self.start, 1),
                "finished": final,
                "findings": list(self.findings.values()),
            }
            tmp = Path(self.stats_path + ".tmp")
            tmp.write_text(json.dumps(report, indent=1))
            tmp.replace(self.stats_path)


STATS = Stats()


def call(target: str, api: str, fn, *args, bad: dict[str, str] | None = None, core: bool = False):
    """Calls ``fn(*args)`` under the oracle; returns its result or None when it raised.

    ``bad``: argument name -> problem ("dtype", "shape", "nonfinite") the classifier found; an empty dict
    means every argument is valid; None means the validity of the arguments is not predicted.
    """
    STATS.calls[api] = STATS.calls.get(api, 0) + 1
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


# ---- targets -------------------------------------------------------------------------------------------
def kinematics_target(fdp: atheris.FuzzedDataProvider) -> None:
    robot = fdp.PickValueInList(ROBOTS)
    zeta = consume_array(fdp, (robot.n_dof,))
    problem, _ = classify(zeta, (robot.n_dof,))
    bad = {} if problem is None else {"zeta": problem}
    frame = fdp.ConsumeUnicodeNoSurrogates(8) if rarely(fdp) else fdp.PickValueInList(robot.frame_names)
    frame_ok = frame in robot.frame_names
    t = "kinematics"
    call(t, "VehicleManipulator.ee_pose", robot.ee_pose, zeta, bad=bad)
    frame_bad = bad if frame_ok else None
    call(t, "VehicleManipulator.frame_pose", robot.frame_pose, zeta, frame, bad=frame_bad)
    call(t, "VehicleManipulator.jacobian", robot.jacobian, zeta, frame, bad=frame_bad)
    call(t, "VehicleManipulator.jacobian_body_twist", robot.jacobian_body_twist, zeta, frame, bad=frame_bad)
    call(t, "VehicleManipulator.jacobian_split", robot.jacobian_split, zeta, frame, bad=frame_bad)
    m, d = robot.core_model, robot.core_data
    call(t, "_core.forward_kinematics", _core.forward_kinematics, m, d, zeta, bad=bad, core=True)
    index = fdp.ConsumeInt(8) if rarely(fdp) else fdp.ConsumeIntInRange(0, m.n_frames) - int(rarely(fdp))
    J = np.zeros((6, robot.n_dof), order="F")
    if rarely(fdp):
        J = fdp.PickValueInList(
            [
                np.zeros((6, robot.n_dof)),
                np.zeros((5, robot.n_dof), order="F"),
                np.zeros((6, robot.n_dof), dtype=np.float32, order="F"),
                np.zeros(6 * robot.n_dof),
            ]
        )
    call(t, "_core.frame_jacobian", _core.frame_jacobian, m, d, index, J, core=True)
    call(t, "_core.frame_jacobian_body_twist", _core.frame_jacobian_body_twist, m, d, index, J, core=True)
    rows = fdp.ConsumeIntInRange(0, 7)
    Jin = consume_array(fdp, (rows, robot.n_dof))
    J_c = np.zeros((rows, robot.n_actuated), order="F")
    J_u = np.zeros((rows, robot.n_dof - robot.n_actuated), order="F")
    out = call(t, "_core.split_columns", _core.split_columns, m, Jin, J_c, J_u, core=True)
    problem, ref = classify(Jin, (rows, robot.n_dof), allow_inf=True)
    if out is None and problem is None and not np.array_equal(J_c, ref[:, robot.actuated_indices], equal_nan=True):
        STATS.finding(t, "wrong result", "_core.split_columns: J_c differs from the columns of J")


def dh_target(fdp: atheris.FuzzedDataProvider) -> None:
    n = 0 if rarely(fdp, 20) else 1 + fdp.ConsumeIntInRange(0, 6)
    cols = fdp.ConsumeIntInRange(0, 6) if rarely(fdp) else 4
    dh = consume_array(fdp, (n, cols))
    kwargs = {}
    if rarely(fdp, 2):
        kinds = ["R", "P", "R", "P", "X", "", "r"]
        kwargs["joint_types"] = [fdp.PickValueInList(kinds) for _ in range(n - int(rarely(fdp)) + int(rarely(fdp)))]
    for name in ("lower", "upper", "velocity_limit"):
        if rarely(fdp, 2):
            kwargs[name] = consume_array(fdp, (n,))
    if rarely(fdp, 4):
        kwargs["T_vehicle_base"] = consume_array(fdp, (4, 4))
    if rarely(fdp, 4):
        kwargs["convention"] = fdp.PickValueInList(["standard", "modified", "craig"])
    robot = call("dh", "VehicleManipulator.from_dh", lambda: aeroqp.VehicleManipulator.from_dh(dh, **kwargs))
    if robot is not None:
        call("dh", "VehicleManipulator.jacobian", robot.jacobian, np.zeros(robot.n_dof), bad={})


def urdf_target(fdp: atheris.FuzzedDataProvider) -> None:
    text = consume_text_edits(fdp, fdp.PickValueInList(URDF_TEXTS).encode())
    xml = text.decode("utf-8", errors="replace")
    robot = call(
        "urdf",
        "VehicleManipulator.from_urdf_string",
        lambda: aeroqp.VehicleManipulator.from_urdf_string(xml, ee_frame="ee"),
    )
    if robot is not None:
        call("urdf", "VehicleManipulator.jacobian", robot.jacobian, np.linspace(-1, 1, robot.n_dof), bad={})


def chain_target(fdp: atheris.FuzzedDataProvider) -> None:
    text = consume_text_edits(fdp, fdp.PickValueInList(CHAIN_TEXTS).encode())
    chain = text.decode("utf-8", errors="replace")
    model = call("chain", "_core.chain_from_string", _core.chain_from_string, chain, core=True)
    if model is None:
        return
    again = call("chain", "_core.chain_to_string", _core.chain_to_string, model, core=True)
    if again is not None and _core.chain_to_string(_core.chain_from_string(again)) != again:
        STATS.finding("chain", "round trip", "chain_to_string(chain_from_string(text)) is not a fixed point")
    data = _core.KinematicsData(model)
    call("chain", "_core.forward_kinematics", _core.forward_kinematics, model, data, np.zeros(model.n_dof), bad={})


TARGETS = [kinematics_target, kinematics_target, dh_target, urdf_target, chain_target]
if hasattr(aeroqp, "HQP"):
    from hqp_target import hqp_target

    TARGETS += [hqp_target, hqp_target, hqp_target]


def one_input(data: bytes) -> None:
    STATS.current_input = data
    STATS.inputs += 1
    fdp = atheris.FuzzedDataProvider(data)
    fdp.PickValueInList(TARGETS)(fdp)
    STATS.flush()
    if STATS.total_calls >= STATS.limit:
        STATS.flush(final=True)
        os._exit(0)


def main() -> None:
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
