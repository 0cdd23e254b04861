"""``carma-workspace``: the workspace of CARMA swept at 10 deg joint steps (seed 003 Sec. V-A, Fig. 7).

Every combination of the four absolute joint angles, each from its lower to its upper limit in 10 deg steps,
goes through the forward kinematics; the figure shows the reached end-effector positions in the arm plane
with the retracted state, the 200 mm retracted envelope and the pick-and-place path of Sec. V-B.
"""

from __future__ import annotations

import time

import numpy as np

from aeroqp.errors import BoundsError
from aeroqp.models import carma, carma_kinematics
from aeroqp.scenarios import ScenarioResult, register

STEP_RAD = np.deg2rad(10.0)
"""Joint discretisation of the sweep, seed 003 Sec. V-A."""
GRID_CELL_M = 0.005
"""Not in seed 003: cell size of the occupancy grid used to measure the swept area."""
RETRACTED_ENVELOPE_M = 0.200
"""Longest side of the retracted envelope, 200 x 130 x 130 mm (seed 003 Sec. II)."""


def sweep(step_rad: float = STEP_RAD, params: carma.CarmaParameters | None = None) -> tuple[np.ndarray,
                                                                                            np.ndarray]:
    """All joint combinations theta (N, 4) [rad] at ``step_rad`` within the joint limits, and E (N, 2) [m]."""
    if not np.isfinite(step_rad) or step_rad <= 0.0:
        raise BoundsError(f"step_rad: must be a finite angle > 0, got {step_rad}")
    p = params or carma.DEFAULT
    axes = [np.arange(lo, hi + 1e-9, step_rad) for lo, hi in zip(p.theta_min_rad, p.theta_max_rad, strict=True)]
    theta = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, carma.N_JOINTS)
    return theta, carma_kinematics.forward(theta, p)


def _occupied_cells(p: np.ndarray) -> int:
    """Number of GRID_CELL_M x GRID_CELL_M cells holding at least one of the positions p (N, 2) [m]."""
    ij = np.floor(p / GRID_CELL_M).astype(np.int64)
    ij -= ij.min(axis=0)
    # One integer per cell (row-major over the occupied box): np.unique of a 1-D array, not of rows.
    return int(np.unique(ij[:, 0] * (ij[:, 1].max() + 1) + ij[:, 1]).size)


def _nm(x: object) -> float | list[float]:
    """Lengths rounded to the nanometre (drops round-off such as -1e-16 m from the JSON)."""
    return (np.round(np.asarray(x, dtype=float), 9) + 0.0).tolist()


@register("carma-workspace", "CARMA workspace swept at 10 deg joint steps (seed 003 Sec. V-A, Fig. 7)")
def run(seed: int = 0, duration: float | None = None) -> ScenarioResult:
    """Sweep the workspace (``seed`` and ``duration`` are unused: the sweep is deterministic and static)."""
    del seed, duration
    wall_start = time.perf_counter()
    theta, p_base_ee = sweep()
    reach = np.linalg.norm(p_base_ee, axis=1)
    cells = _occupied_cells(p_base_ee)
    retracted = carma_kinematics.joint_positions(carma.THETA_RETRACTED_RAD)
    extent = retracted.max(axis=0) - retracted.min(axis=0)
    metrics = {
        "n_configurations": int(theta.shape[0]),
        "step_deg": float(np.rad2deg(STEP_RAD)),
        "x_range_m": _nm([p_base_ee[:, 0].min(), p_base_ee[:, 0].max()]),
        "y_range_m": _nm([p_base_ee[:, 1].min(), p_base_ee[:, 1].max()]),
        "max_reach_m": _nm(reach.max()),
        "min_reach_m": _nm(reach.min()),
        "swept_area_m2": float(cells * GRID_CELL_M**2),
        "retracted_extent_m": _nm(extent),
        "retracted_fits_envelope": bool(np.all(extent <= RETRACTED_ENVELOPE_M)),
        "wall_time_s": time.perf_counter() - wall_start,
    }

    def plot(path: str) -> None:
        _plot(path, p_base_ee, retracted, metrics)

    return ScenarioResult("carma-workspace", metrics, {"theta": theta, "p_base_ee": p_base_ee}, plot)


def _plot(path: str, p_base_ee: np.ndarray, retracted: np.ndarray, m: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aeroqp.scenarios.carma_track import reference

    fig, ax = plt.subplots(figsize=(9.0, 5.6))
    ax.scatter(p_base_ee[:, 1], p_base_ee[:, 0], s=0.3, c="C0", alpha=0.15, linewidths=0)
    path_ref = reference(np.linspace(0.0, 2.0, 200))[0]
    ax.plot(path_ref[:, 1], path_ref[:, 0], "C3", lw=2.0, label="pick-and-place path (eq 2-3)")
    ax.plot(retracted[:, 1], retracted[:, 0], "k-o", ms=3, lw=2.0, label="retracted state")
    y_mid = 0.5 * (retracted[:, 1].min() + retracted[:, 1].max())
    ax.add_patch(plt.Rectangle((y_mid - RETRACTED_ENVELOPE_M / 2, -0.065), RETRACTED_ENVELOPE_M, 0.130,
                               fill=False, ls="--", ec="k", lw=0.8,
                               label="200 x 130 mm retracted envelope (placement illustrative)"))
    ax.plot(0.0, 0.0, "k^", ms=8, label="joint 1 (O_1) on the base")
    ax.plot([], [], "o", color="C0", ms=4, label=f"end effector, {m['n_configurations']} joint combinations")
    ax.invert_yaxis()
    ax.set(xlabel="y_0 [m] (forward)", ylabel="x_0 [m] (down)", aspect="equal",
           title=f"CARMA workspace, {m['step_deg']:.0f} deg joint steps (cf. seed 003 Fig. 7)\n"
                 f"reach {1e3 * m['min_reach_m']:.0f}-{1e3 * m['max_reach_m']:.0f} mm, "
                 f"swept area {1e4 * m['swept_area_m2']:.0f} cm^2")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
