"""Coverage-guided fuzzing (atheris / libFuzzer) of aeroqp's public Python API and the _core bindings.

Each input is decoded by a FuzzedDataProvider into one target's calls:

- ``kinematics``: VehicleManipulator pose / Jacobian methods and the _core hot path (forward_kinematics,
  frame_jacobian, frame_jacobian_body_twist, split_columns) with arbitrary zeta values (any double, NaN,
  Inf), dtypes, shapes, memory layouts, frame names and indices, output arrays;
- ``dh``: VehicleManipulator.from_dh with arbitrary tables, joint types and limits;
- ``urdf``: from_urdf_string on byte-level edits of the shipped models' URDF text;
- ``chain``: _core.chain_from_string (the C++ aeroqp-chain parser) on edits of a model's chain text;
- ``tasks``: the C++ elementary behaviors (aeroqp.tasks) with arbitrary parameters, targets, bounds and
  feed-forwards (tasks_target.py);
- ``hqp`` (when aeroqp.HQP exists): hierarchies of random equality / inequality levels (see hqp_target).

The oracle (a finding when violated): every exception is an aeroqp.errors.AeroqpError (pybind11's
"incompatible function arguments" TypeError is allowed for _core calls given a wrong Python type); a bad
argument the tests' classifier recognises raises the expected typed error naming it; no returned array
holds NaN or Inf; a valid argument never raises. Findings are recorded (not raised) so the campaign goes
on; each distinct one is saved as a reproducer input. A crash (signal) ends the process: libFuzzer writes
the input as ``crash-*`` under the artifact prefix.

Environment: AEROQP_FUZZ_TARGETS (comma-separated target names; default all), AEROQP_FUZZ_CALLS (stop
after this many API calls), AEROQP_FUZZ_STATS (JSON file written
every few seconds and at the end), AEROQP_FUZZ_FINDINGS (directory for reproducers), AEROQP_FUZZ_RAISE=1
(re-raise the first finding: replay a reproducer with ``python fuzz_bindings.py <file>``).
Run through ``bench/fuzz/run.py`` (``make fuzz``).
"""

from __future__ import annotations

import os
import sys

import atheris
from kinematics_targets import chain_target, dh_target, kinematics_target, urdf_target
from oracle import STATS
from tasks_target import tasks_target

import aeroqp

TARGETS = [kinematics_target, kinematics_target, dh_target, urdf_target, chain_target, tasks_target, tasks_target]
if hasattr(aeroqp, "HQP"):
    from hqp_target import hqp_target

    TARGETS += [hqp_target, hqp_target, hqp_target]
if os.environ.get("AEROQP_FUZZ_TARGETS"):  # e.g. "kinematics,dh": only these targets
    chosen = os.environ["AEROQP_FUZZ_TARGETS"].split(",")
    TARGETS = [t for t in TARGETS if t.__name__.removesuffix("_target") in chosen]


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
