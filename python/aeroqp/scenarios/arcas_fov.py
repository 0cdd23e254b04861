"""Scenario ``arcas-fov``: the experiment of seed 000 section VII, two ARCAS aerial manipulators.

UAVM1 (a transporting robot, compound behavior EEC+MJL) flies its end effector toward UAVM2 along the world
y axis, on the reference the centralized layer computes (eq 8-10). UAVM2 (an auxiliary robot, FoV+MJL)
points the camera on its end effector at UAVM1's end effector (eq 16-17). When the distance between the
vehicles falls below d_IV = 6 m while they approach (rule R3), UAVM2's supervisor switches to IV+FoV+MJL and
UAVM2 backs away, keeping the camera on UAVM1; R4 switches it back. Each UAVM runs the second layer at 50 Hz
(NSB hierarchy, eq 12-13, with the compensation of the measured roll/pitch rates unless ``no_compensation``)
and is flown by the inner position/yaw loop of :mod:`aeroqp.plants.multirotor` at 500 Hz in wind gusts;
the stacked references of both UAVMs pass through the velocity scaling filter of eq 18-19.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

import aeroqp as aq
from aeroqp import progress, tasks
from aeroqp.behaviors import (
    EEC_MJL,
    FOV_MJL,
    ActivationBlend,
    CompoundBehavior,
    CompoundHierarchy,
    RuleMonitor,
    Supervisor,
    VelocityScalingFilter,
    paper_automaton,
)
from aeroqp.coordination import Formation, FrameMotion, QuinticSegment, log_so3
from aeroqp.plants.multirotor import MultirotorParams, MultirotorPlant, WindGust
from aeroqp.scenarios import ScenarioResult, register

NAME = "arcas-fov"


@dataclass(frozen=True)
class Params:
    """Every number of the scenario, with its source (seed 000 section VII unless said otherwise)."""

    dt_kin_s: float = 0.02  # second layer at 50 Hz, seed 000 section VI-A
    dt_plant_s: float = 0.002  # plant and inner loop at 500 Hz, chosen (faster than the 50 Hz layer)
    duration_s: float = 60.0  # chosen: convergence, approach, back-off and hold
    d_iv_m: float = 6.0  # safety distance, seed 000 section VII
    dwell_s: float = 1.0  # dt of rules R1/R2: the paper gives no value, chosen
    approach_tol_mps: float = 0.03  # "moving toward" deadband of R3/R4: chosen (0 in the paper) against hover noise
    # UAVM1: vehicle 9 m from UAVM2 along y, facing it; its end effector moves 4 m toward UAVM2 in 30 s
    # (chosen: the paper shows the motion along y from 26 s, Fig. 3, without numbers); the distance
    # crosses d_IV at about 0.15 m/s.
    p_v1_m: tuple[float, float, float] = (0.0, 0.0, 1.6)
    yaw1_rad: float = np.pi / 2
    q1_rad: tuple[float, ...] = (0.0, 0.35, -0.7, 0.0, 0.35, 0.0)
    p_v2_m: tuple[float, float, float] = (0.0, 9.0, 1.6)
    yaw2_rad: float = -np.pi / 2
    # UAVM2's camera starts pointing almost straight down (Fig. 7(a)): FoV index ~ 0 (Fig. 4(b))
    q2_rad: tuple[float, ...] = (0.0, 0.75, 0.75, 0.0, 0.0, 0.0)
    approach_start_s: float = 8.0
    approach_duration_s: float = 30.0
    approach_length_m: float = 4.0
    # second-layer gains (the paper gives none): chosen
    gain_eec: float = 2.0  # [1/s]
    gain_fov: float = 1.5  # [1/s]
    gain_iv: float = 4.0  # [1/s]
    gain_mjl: float = 2.0  # [1/s]
    # velocity scaling filter, seed 000 eq 18-19 (gains not given in the paper): chosen
    accel_vehicle: float = 2.0  # [m/s^2]
    accel_yaw: float = 3.0  # [rad/s^2]
    accel_joint: float = 6.0  # [rad/s^2]
    gain_av: float = 10.0  # [1/s]
    alpha_gamma: float = 0.5
    alpha_f: float = 1.0
    blend_s: float = 0.25  # duration of the alternative activation blend, chosen (it delays a safety switch)
    # wind gusts (indoor airflow disturbances, section VII): chosen
    wind_mean_mps: tuple[float, float, float] = (0.3, 0.0, 0.0)
    wind_sigma_mps: float = 0.4
    wind_tau_s: float = 2.0
    fov_converged: float = 0.99  # FoV index (eq 20) counted as converged, the goal of this package


def _metrics(s: dict[str, np.ndarray], P: Params, switches: int, wall_s: float, options: dict) -> dict:
    """The JSON metrics of a run from its logged series (distances in m, angles in rad, times in s)."""
    t = s["t"]
    fov = s["fov_index"]
    converged = np.flatnonzero(fov >= P.fov_converged)
    t_conv = float(t[converged[0]]) if converged.size else None
    after = fov[converged[0]:] if converged.size else fov[-1:]
    pos_err = np.linalg.norm(s["ee1_pos_err"], axis=1)
    ori_err = s["ee1_ori_err"]
    iv_on = np.flatnonzero(s["state2_iv"])
    return {
        "min_distance_m": float(s["distance"].min()),
        "safety_distance_m": P.d_iv_m,
        "fov_index_initial": float(fov[0]),
        "fov_index_final": float(fov[-1]),
        "fov_index_min_after_convergence": float(after.min()),
        "fov_convergence_time_s": t_conv,
        "fov_index_min_during_iv": float(fov[s["state2_iv"]].min()) if s["state2_iv"].any() else None,
        "ee_pos_err_rms_m": float(np.sqrt(np.mean(pos_err**2))),
        "ee_pos_err_max_m": float(pos_err.max()),
        "ee_ori_err_rms_rad": float(np.sqrt(np.mean(ori_err**2))),
        "ee_ori_err_max_rad": float(ori_err.max()),
        "supervisor_switches": int(switches),
        "iv_activation_time_s": float(t[iv_on[0]]) if iv_on.size else None,
        "uavm2_backoff_m": float(s["p_v2"][:, 1].max() - s["p_v2"][0, 1]),
        "sigma_mjl_max": float(max(s["sigma_mjl1"].max(), s["sigma_mjl2"].max())),
        "gamma_min": float(s["gamma"].min()),
        "sim_time_s": round(t.size * P.dt_kin_s, 9),
        "wall_time_s": float(wall_s),
        "compensation": not options["no_compensation"],
        "activation_blend": bool(options["activation_blend"]),
        "wind": not options["no_wind"],
    }


def _plot(s: dict[str, np.ndarray], P: Params, states2: list[str], path: str) -> None:
    """The figure of seed 000 Fig. 3-6 plus UAVM2's supervisor state, written as PNG to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = s["t"]
    fig, ax = plt.subplots(4, 2, figsize=(12, 13), constrained_layout=True)
    labels = ("x", "y", "z")
    for k in range(3):
        ax[0, 0].plot(t, s["p_e1"][:, k], "-", color=f"C{k}", label=f"UAVM1 {labels[k]}")
        ax[0, 0].plot(t, s["p_cam2"][:, k], "--", color=f"C{k}", label=f"UAVM2 {labels[k]}")
        ax[0, 1].plot(t, s["p_v1"][:, k], "-", color=f"C{k}", label=f"UAVM1 {labels[k]}")
        ax[0, 1].plot(t, s["p_v2"][:, k], "--", color=f"C{k}", label=f"UAVM2 {labels[k]}")
    ax[0, 0].set_title("end-effector positions [m] (Fig. 3a)")
    ax[0, 1].set_title("vehicle positions [m] (Fig. 3b)")
    ax[1, 0].plot(t, s["distance"], label="||p_V1 - p_V2||")
    ax[1, 0].axhline(P.d_iv_m, color="k", ls=":", label=f"d_IV = {P.d_iv_m} m")
    ax[1, 0].set_title(f"vehicle distance [m] (Fig. 4a), min {s['distance'].min():.3f} m")
    ax[1, 1].plot(t, s["fov_index"])
    ax[1, 1].axhline(P.fov_converged, color="k", ls=":")
    ax[1, 1].set_ylim(-0.1, 1.05)
    ax[1, 1].set_title("FoV index, eq 20 (Fig. 4b)")
    for k in range(3):
        ax[2, 0].plot(t, s["z_cam2"][:, k], label=f"{labels[k]}")
    ax[2, 0].set_title("UAVM2 camera axis z_E2 in the world frame (Fig. 5b: its rotation about x)")
    for k in range(3):
        ax[2, 1].plot(t, s["ee1_pos_err"][:, k], label=labels[k])
    ax[2, 1].set_title("UAVM1 end-effector position error [m] (Fig. 6a)")
    ax[3, 0].plot(t, s["ee1_ori_err"], label="angle of R_d R^T")
    ax[3, 0].set_title("UAVM1 end-effector orientation error [rad] (Fig. 6b)")
    names = list(dict.fromkeys(states2))
    codes = np.array([names.index(x) for x in states2])
    ax[3, 1].step(t, codes, where="post", label="UAVM2")
    ax[3, 1].set_yticks(range(len(names)), names)
    ax[3, 1].set_title("UAVM2 supervisor state")
    for a in ax.flat:
        a.set_xlabel("t [s]")
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7, ncol=2)
    fig.savefig(path, dpi=110)
    plt.close(fig)


class _Uavm:
    """One aerial manipulator's second layer: its tasks, supervisor and one hierarchy per supervisor state.

    tasks: elementary behavior name -> kernel task (:mod:`aeroqp.tasks`), refreshed by :meth:`update`.
    """

    def __init__(self, robot: aq.VehicleManipulator, tasks: dict, supervisor: Supervisor,
                 blend: ActivationBlend | None, compensate: bool):
        self.robot = robot
        self.tasks = tasks
        self.supervisor = supervisor
        self.blend = blend
        self.hierarchies = {name: CompoundHierarchy(state.behavior, tasks, robot, compensate=compensate)
                            for name, state in supervisor.automaton.states.items()}

    def update(self, zeta: np.ndarray) -> None:
        """Kinematics at the measured zeta, then every task (targets must be set before)."""
        self.robot.update(zeta)
        for task in self.tasks.values():
            task.update(self.robot.core_data)

    def velocity(self, t: float, zeta_u_dot: np.ndarray, p_self: np.ndarray, v_self: np.ndarray,
                 p_other: np.ndarray, v_other: np.ndarray) -> np.ndarray:
        """Supervisor step on the measured signals, then the selected compound behavior's velocity."""
        previous = self.supervisor.state_name
        state = self.supervisor.step(t, float(self.tasks["MJL"].value[0]), p_self, v_self, p_other, v_other)
        v_new = self.hierarchies[state.name].solve(zeta_u_dot)
        if self.blend is None:
            return v_new
        if state.name != previous:
            self.blend.start(t, previous)
        if not self.blend.active(t):
            return v_new
        v_old = self.hierarchies[self.blend.previous].solve(zeta_u_dot)
        return self.blend.blend(t, v_old, v_new)


def _plant(robot: aq.VehicleManipulator, zeta0: np.ndarray, P: Params, wind: WindGust | None) -> MultirotorPlant:
    return MultirotorPlant(zeta0, robot.lower, robot.upper, robot.velocity_limit, MultirotorParams(), wind,
                           P.dt_plant_s)


def simulate(P: Params, seed: int, duration_s: float, *, no_compensation: bool = False,
             activation_blend: bool = False, no_wind: bool = False):
    """Run the experiment; returns (series, UAVM2 state per step, number of supervisor switches, wall time)."""
    wall0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    robot1, robot2 = aq.models.load("arcas"), aq.models.load("arcas")
    zeta1 = np.r_[P.p_v1_m, P.yaw1_rad, 0.0, 0.0, P.q1_rad]
    zeta2 = np.r_[P.p_v2_m, P.yaw2_rad, 0.0, 0.0, P.q2_rad]

    def wind() -> WindGust | None:
        return None if no_wind else WindGust(np.array(P.wind_mean_mps), P.wind_sigma_mps, P.wind_tau_s, rng)

    plant1, plant2 = _plant(robot1, zeta1, P, wind()), _plant(robot2, zeta2, P, wind())
    # first layer: the absolute frame is UAVM1's end effector (one transporting robot), moved along +y
    T_ee1 = robot1.ee_pose(zeta1)
    start = FrameMotion(T_ee1[:3, 3], T_ee1[:3, :3])
    trajectory = QuinticSegment(start.p, start.p + np.array([0.0, P.approach_length_m, 0.0]), start.R, start.R,
                                P.approach_start_s, P.approach_duration_s)
    formation = Formation.from_poses(start, {"UAVM1": start})

    def supervisor(functional: CompoundBehavior, inter_vehicle: bool) -> Supervisor:
        monitor = RuleMonitor(P.d_iv_m, P.dwell_s, approach_tol_mps=P.approach_tol_mps)
        return Supervisor(paper_automaton(functional, inter_vehicle=inter_vehicle), monitor)

    def blend() -> ActivationBlend | None:
        return ActivationBlend(P.blend_s) if activation_blend else None

    compensate = not no_compensation
    uavm1 = _Uavm(robot1, {"EEC": tasks.EndEffectorConfiguration(robot1, "ee", P.gain_eec),
                           "MJL": tasks.MechanicalJointLimits(robot1, gain=P.gain_mjl)},
                  supervisor(EEC_MJL, False), blend(), compensate)
    fov = tasks.FieldOfView(robot2, "camera", P.gain_fov)
    iv = tasks.InterVehicleDistance(robot2, robot1.n_dof, P.d_iv_m, tasks.TaskKind.Equality, P.gain_iv)
    uavm2 = _Uavm(robot2, {"FoV": fov, "IV": iv, "MJL": tasks.MechanicalJointLimits(robot2, gain=P.gain_mjl)},
                  supervisor(FOV_MJL, True), blend(), compensate)
    ee1, cam2 = robot1.frame_id("ee"), robot2.frame_id("camera")
    n_c = robot1.n_actuated
    limits = np.r_[[P.accel_vehicle] * 3, P.accel_yaw, [P.accel_joint] * robot1.n_arm]
    scaling = VelocityScalingFilter(2 * n_c, P.dt_kin_s, np.r_[limits, limits], P.gain_av, P.alpha_gamma,
                                    P.alpha_f)
    keys = ("t", "distance", "fov_index", "ee1_pos_err", "ee1_ori_err", "p_e1", "p_cam2", "z_cam2", "p_v1", "p_v2",
            "sigma_mjl1", "sigma_mjl2", "state2_iv", "gamma")
    log: dict[str, list] = {k: [] for k in keys}
    states2: list[str] = []
    for k in progress.steps(int(round(duration_s / P.dt_kin_s)), NAME):
        t = k * P.dt_kin_s
        z1, z2 = plant1.zeta, plant2.zeta
        p1, p2 = z1[:3], z2[:3]
        v1, v2 = plant1.v.copy(), plant2.v.copy()
        ref1 = formation.references(trajectory(t), t)["UAVM1"]
        uavm1.tasks["EEC"].set_target(ref1.T, ref1.twist)
        uavm1.update(z1)
        T_e1 = robot1.core_data.frame_pose(ee1)
        # UAVM2 points its camera at UAVM1's measured end effector; the target's velocity is the planned one
        # the centralized layer (on board UAVM1, section VI-A) computes
        fov.set_target(T_e1[:3, 3], ref1.v)
        iv.set_other(p1, v1)
        uavm2.update(z2)
        T_c2 = robot2.core_data.frame_pose(cam2)
        nominal = np.r_[uavm1.velocity(t, plant1.zeta_u_dot, p1, v1, p2, v2),
                        uavm2.velocity(t, plant2.zeta_u_dot, p2, v2, p1, v1)]
        smooth = scaling.step(nominal)
        plant1.command(smooth[:n_c])
        plant2.command(smooth[n_c:])
        log["t"].append(t)
        log["distance"].append(float(np.linalg.norm(p1 - p2)))
        log["fov_index"].append(fov.index)
        log["ee1_pos_err"].append(ref1.p - T_e1[:3, 3])
        log["ee1_ori_err"].append(float(np.linalg.norm(log_so3(ref1.R @ T_e1[:3, :3].T))))
        log["p_e1"].append(T_e1[:3, 3].copy())
        log["p_cam2"].append(T_c2[:3, 3].copy())
        log["z_cam2"].append(T_c2[:3, 2].copy())
        log["p_v1"].append(p1)
        log["p_v2"].append(p2)
        log["sigma_mjl1"].append(float(uavm1.tasks["MJL"].value[0]))
        log["sigma_mjl2"].append(float(uavm2.tasks["MJL"].value[0]))
        log["state2_iv"].append("IV" in uavm2.supervisor.state.modes)
        log["gamma"].append(scaling.gamma)
        states2.append(uavm2.supervisor.state_name)
        plant1.advance(P.dt_kin_s)
        plant2.advance(P.dt_kin_s)
    series = {k: np.asarray(v) for k, v in log.items()}
    switches = len(uavm1.supervisor.switches) + len(uavm2.supervisor.switches)
    return series, states2, switches, time.perf_counter() - wall0


OPTIONS = {
    "no-compensation": "run the second layer without the eq 12 compensation of the measured roll/pitch rates",
    "activation-blend": "smooth behavior switches with the continuous activation blend instead of eq 18-19 alone",
    "no-wind": "still air (no wind gusts)",
}


@register(NAME, "seed 000 VII: UAVM2 keeps its camera on UAVM1 and backs away below 6 m (FoV, IV, supervisor)",
          OPTIONS)
def run(seed: int = 0, duration: float | None = None, *, no_compensation: bool = False,
        activation_blend: bool = False, no_wind: bool = False) -> ScenarioResult:
    """Run ``arcas-fov`` for ``duration`` s (default :attr:`Params.duration_s`)."""
    P = Params()
    duration_s = P.duration_s if duration is None else float(duration)
    options = dict(no_compensation=no_compensation, activation_blend=activation_blend, no_wind=no_wind)
    series, states2, switches, wall = simulate(P, seed, duration_s, **options)
    metrics = _metrics(series, P, switches, wall, options)
    return ScenarioResult(NAME, metrics, series, lambda path: _plot(series, P, states2, path))
