"""``carma-track``: the sinusoidal pick-and-place of seed 003 Sec. V-B with base-wrench estimation (Sec. V-C).

Closed loop at the potentiometer period: reference (eq 2-5) -> inverse kinematics (Sec. III-B, retractable
branch) -> four independent PIDs with back-calculation anti-windup (Sec. III-B) -> simulated arm with DC
gearmotors, dry friction and noisy potentiometers (plants.carma). In parallel, the potentiometer readings go
through the filter of eq 6 and the inverse dynamics of eq 1 to estimate the wrench on the base, compared with
the true wrench (Pinocchio's RNEA on the true motion); the estimation delay is the shift that best aligns
the two, found by minimising the fitting error as in the paper.
"""

from __future__ import annotations

import time

import numpy as np

from aeroqp import progress
from aeroqp.control.filters import SecondOrderLowPass
from aeroqp.control.pid import PID
from aeroqp.dynamics.planar_rnea import PlanarArm
from aeroqp.errors import BoundsError
from aeroqp.models import carma_kinematics
from aeroqp.plants.carma import CarmaPlant, CarmaPlantParameters
from aeroqp.scenarios import ScenarioResult, register

# --- seed 003 parameters -------------------------------------------------------------------------------------
TS_S = 0.0121
"""Potentiometer sampling period (seed 003 Sec. V-C); the joint controllers run at the same period (plausible:
the paper gives no separate control rate for the Arduino loop)."""
KP = 2.38
KI_PER_SAMPLE = 0.00477
KD_PER_SAMPLE = 0.477
"""PID gains of seed 003 Sec. III-B, read as the per-sample gains of a discrete PID
u_k = Kp e_k + Ki sum(e) + Kd (e_k - e_(k-1)) (an interpretation; the paper gives no units). As continuous
gains (Kd = 0.477 s), the derivative would weigh 0.477 / 12.1 ms = 39 per rad of change per sample and drive
the simulated motors into saturated chatter."""
U_CLIP = (-1.0, 1.0)
"""Clip values C-, C+ of the PID outputs, normalised motor voltages (seed 003 Sec. III-B)."""
FILTER_TAU_S = 0.045
"""Time constant of the derivative filter, seed 003 eq 6."""
PAPER_RMSE_X_M = 0.0121
PAPER_RMSE_Y_M = 0.0096
"""Hardware tracking RMSE along x / y (seed 003 Sec. V-B)."""
PAPER_DELAY_S = 0.0832
"""Delay between measured and estimated wrenches on the hardware (seed 003 Sec. V-C)."""
DEFAULT_DURATION_S = 10.0
"""Not in seed 003 (Fig. 8's span is not given): five periods of the 2 s reference."""
SETTLE_S = 2.0
"""Not in seed 003: the arm first holds the reference's start pose for this long (unrecorded), so that the
run starts from a held pose as an experiment does, not from motors switched on under gravity."""
PLANT_SUBSTEPS = 11
"""Integration substeps per control period (1.1 ms; not a paper value)."""
MAX_DELAY_S = 0.25
"""Search range of the delay fit (not a paper value; three times the paper's delay)."""


def reference(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """End-effector reference p_ref (N, 2) [m] in the base frame and theta_3, theta_4 (N,) [rad], seed 003 eq 2-5."""
    c = np.cos(np.pi * t)
    x_ref = 0.035 * np.cos(np.pi / 2 * c + np.pi) + 0.3  # eq 2
    y_ref = 0.12 * np.sin(np.pi / 2 * c + np.pi) + 0.1  # eq 3
    theta3_ref = -np.pi / 4 * c  # eq 4
    theta4_ref = -np.pi / 8 * c  # eq 5
    return np.stack([x_ref, y_ref], axis=-1), theta3_ref, theta4_ref


def fit_delay(t: np.ndarray, estimate: np.ndarray, t_true: np.ndarray, truth: np.ndarray,
              max_delay_s: float, resolution_s: float = 5e-4) -> float:
    """Delay d >= 0 [s] minimising the normalised fitting error between estimate(t) and truth(t - d).

    estimate (N, m) at times t (N,), truth (M, m) at times t_true (M,), each component scaled by the variance
    of the truth; only samples with t - max_delay_s inside the truth record are used (seed 003 Sec. V-C).
    """
    keep = t - max_delay_s >= t_true[0]
    if np.count_nonzero(keep) < 2:
        raise BoundsError(f"max_delay_s: {max_delay_s} s leaves fewer than two samples to fit the delay")
    scale = np.var(truth, axis=0)
    scale[scale == 0.0] = 1.0
    delays = np.arange(0.0, max_delay_s + resolution_s / 2, resolution_s)
    costs = np.empty(delays.size)
    for i, d in enumerate(delays):
        shifted = np.stack([np.interp(t[keep] - d, t_true, truth[:, c]) for c in range(truth.shape[1])], axis=-1)
        costs[i] = np.sum(np.mean((estimate[keep] - shifted) ** 2, axis=0) / scale)
    return float(delays[np.argmin(costs)])


def _rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(np.square(x), axis=0))


@register("carma-track", "CARMA pick-and-place tracking and base-wrench estimation (seed 003 Sec. V-B, V-C)",
          options={"no-friction": "frictionless joints (ablation of the static/Coulomb/viscous friction)"})
def run(seed: int = 0, duration: float | None = None, no_friction: bool = False) -> ScenarioResult:
    """Simulate ``duration`` s (default 10 s) of the eq 2-5 trajectory after holding its start pose for
    SETTLE_S; metrics and a figure like Fig. 8, 9 and 11. ``seed`` drives the potentiometer noise."""
    duration = DEFAULT_DURATION_S if duration is None else float(duration)
    if not np.isfinite(duration) or duration < 1.0:
        raise BoundsError(f"duration: need at least 1 s of simulated time, got {duration}")
    wall_start = time.perf_counter()
    n_settle = int(round(SETTLE_S / TS_S))
    n = n_settle + int(round(duration / TS_S))
    t = (np.arange(n) - n_settle) * TS_S
    p_ref, theta3_ref, theta4_ref = reference(np.maximum(t, 0.0))
    theta_ref = carma_kinematics.inverse(p_ref, theta3_ref, theta4_ref)

    params = CarmaPlantParameters()
    if no_friction:
        params = CarmaPlantParameters(static_friction_nm=0.0, coulomb_friction_nm=0.0, viscous_friction_nms=0.0)
    plant = CarmaPlant(TS_S, substeps=PLANT_SUBSTEPS, params=params, theta0=theta_ref[0], seed=seed)
    pid = PID(KP, KI_PER_SAMPLE / TS_S, KD_PER_SAMPLE * TS_S, TS_S, u_min=U_CLIP[0], u_max=U_CLIP[1], n=4)
    derivative_filter = SecondOrderLowPass(FILTER_TAU_S, TS_S, n=4)

    theta = np.empty((n, 4))
    u = np.empty((n, 4))
    filtered = np.empty((n, 3, 4))
    motion = np.empty((n, PLANT_SUBSTEPS, 3, 4))
    for k in progress.steps(n, "carma-track"):
        theta[k] = plant.theta
        reading = plant.read_potentiometers()
        filtered[k] = derivative_filter.update(reading)
        u[k] = pid.update(theta_ref[k] - reading)
        plant.step(u[k], log=motion[k])

    fine = motion.reshape(n * PLANT_SUBSTEPS, 3, 4)
    t_fine = (t[:, None] + np.arange(PLANT_SUBSTEPS) * plant.dt).ravel()
    w_true_fine = plant.base_wrench(fine[:, 0], fine[:, 1], fine[:, 2])
    w_est = PlanarArm.carma(gravity_base_m_s2=(params.gravity_m_s2, 0.0)).base_wrench(
        filtered[:, 0], filtered[:, 1], filtered[:, 2])
    # Everything below is over the recorded run t >= 0 (the truth keeps the settling part for the shifts).
    rec = slice(n_settle, n)
    t, p_ref, theta_ref, theta, u, w_est = t[rec], p_ref[rec], theta_ref[rec], theta[rec], u[rec], w_est[rec]
    w_true = w_true_fine[n_settle * PLANT_SUBSTEPS::PLANT_SUBSTEPS]
    p = carma_kinematics.forward(theta)
    err = p - p_ref
    delay = fit_delay(t, w_est, t_fine, w_true_fine, MAX_DELAY_S)
    w_true_shifted = np.stack([np.interp(t - delay, t_fine, w_true_fine[:, c]) for c in range(3)], axis=-1)
    names = ("Fx_N", "Fy_N", "Mz_Nm")
    rms_err = _rms(w_est - w_true)
    rms_err_comp = _rms(w_est - w_true_shifted)
    dyn_rms = _rms(w_true - w_true.mean(axis=0))
    rmse = _rms(err)
    metrics = {
        "rmse_x_m": float(rmse[0]),
        "rmse_y_m": float(rmse[1]),
        "paper_rmse_x_m": PAPER_RMSE_X_M,
        "paper_rmse_y_m": PAPER_RMSE_Y_M,
        "max_err_m": float(np.max(np.linalg.norm(err, axis=1))),
        "theta_rmse_rad": _rms(theta - theta_ref).tolist(),
        "u_max_abs": float(np.max(np.abs(u))),
        "u_saturated_fraction": float(np.mean(np.abs(u) >= 1.0)),
        "wrench_est_rms_err": dict(zip(names, rms_err.tolist(), strict=True)),
        "wrench_est_rms_err_delay_compensated": dict(zip(names, rms_err_comp.tolist(), strict=True)),
        "wrench_true_dynamic_rms": dict(zip(names, dyn_rms.tolist(), strict=True)),
        "wrench_est_delay_s": delay,
        "paper_delay_s": PAPER_DELAY_S,
        "friction": not no_friction,
        "sim_time_s": float(t.size * TS_S),
        "settle_time_s": SETTLE_S,
        "wall_time_s": time.perf_counter() - wall_start,
    }
    recorded = t_fine >= 0.0
    series = {"t": t, "p_ref": p_ref, "p": p, "theta_ref": theta_ref, "theta": theta, "u": u,
              "w_est": w_est, "w_true": w_true, "t_fine": t_fine[recorded], "w_true_fine": w_true_fine[recorded]}

    def plot(path: str) -> None:
        _plot(path, series, metrics)

    return ScenarioResult("carma-track", metrics, series, plot)


def _plot(path: str, s: dict, m: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = s["t"]
    fig, ax = plt.subplots(3, 3, figsize=(15, 10.5))
    for col, (label, key) in enumerate((("x", 0), ("y", 1))):
        ax[0, col].plot(t, s["p_ref"][:, key], "k--", lw=1.2, label="reference (eq 2-3)")
        ax[0, col].plot(t, s["p"][:, key], "C0", lw=1.2, label="simulated")
        ax[0, col].set(ylabel=f"{label} [m]", title=f"{label} response (cf. Fig. 8)")
        ax[0, col].legend(loc="upper right", fontsize=8)
        ax[1, col].plot(t, 1e3 * (s["p"][:, key] - s["p_ref"][:, key]), "C3", lw=1.0)
        ax[1, col].set(ylabel=f"{label} error [mm]",
                       title=f"RMSE {1e3 * m[f'rmse_{label}_m']:.1f} mm (paper {1e3 * m[f'paper_rmse_{label}_m']:.1f})")
    ax[0, 2].plot(s["p_ref"][:, 1], s["p_ref"][:, 0], "k--", lw=1.2, label="reference")
    ax[0, 2].plot(s["p"][:, 1], s["p"][:, 0], "C0", lw=1.0, label="simulated")
    ax[0, 2].invert_yaxis()
    ax[0, 2].set(xlabel="y [m]", ylabel="x [m] (down)", title="xy path (cf. Fig. 9)")
    ax[0, 2].legend(fontsize=8)
    for j in range(4):
        ax[1, 2].plot(t, s["u"][:, j], lw=0.8, label=f"u{j + 1}")
    ax[1, 2].set(ylabel="normalised voltage", title="PID outputs", ylim=(-1.05, 1.05))
    ax[1, 2].legend(fontsize=8, ncol=4)
    d = m["wrench_est_delay_s"]
    for c, (label, unit) in enumerate((("F_x", "N"), ("F_y", "N"), ("M_z", "N m"))):
        a = ax[2, c]
        a.plot(s["t_fine"], s["w_true_fine"][:, c], "k", lw=0.8, label="true (Pinocchio RNEA)")
        a.plot(t, s["w_est"][:, c], "C1", lw=1.0, label="estimated (eq 6 + eq 1)")
        a.plot(t - d, s["w_est"][:, c], "C2", lw=0.8, alpha=0.8, label=f"estimated, shifted {1e3 * d:.1f} ms")
        a.set(xlabel="t [s]", ylabel=f"{label} [{unit}]", title=f"{label} on the base (cf. Fig. 11)")
        a.legend(fontsize=7, loc="upper right")
    for a in ax[:2, :2].ravel():
        a.set_xlabel("t [s]")
    fig.suptitle("CARMA pick-and-place (seed 003 Sec. V-B/C), simulated with friction"
                 if m["friction"] else "CARMA pick-and-place (seed 003 Sec. V-B/C), frictionless ablation")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
