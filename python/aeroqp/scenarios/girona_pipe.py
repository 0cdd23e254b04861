"""``girona-pipe``: GIRONA500 I-AUV inspecting a pipe with contact-force control (seed 002, Sec. V).

Closed loop at the control period ``CONTROL_PERIOD_S``:
  wrist F/T sensor -> adaptive admittance (eq 1-2) moves the stiff desired end-effector frame of the path
  (Sec. V-B) to the compliant one -> task-priority kinematic control with the kernel's hierarchical solver:
  joint limits (inequality with the activation function of eq 17-18) > vehicle yaw (nominal, eq 19) >
  [locks of Algorithm 1 / eq 22] > end-effector configuration (quaternion error, eq 20), weighted damped
  least squares -> vehicle velocity references (surge, sway, heave, yaw rate) and arm joint speeds, plus
  a fraction of the feed-forward wrench of eq 3 on the thrusters -> the underwater plant
  (:mod:`aeroqp.plants.underwater`): PI velocity control with first-order saturated thrusters, slow heave,
  passive roll and pitch, dead-band screw-driven arm, compliant contact with the real pipe.

The mission follows Sec. V-C: approach the first path point with the admittance at its default
parameters; once in contact and settled, set the desired force (8 N along z of {E}) and let the stiffness
adapt; then follow the rectangular path of Fig. 4 around and along the pipe, twice crossing its top, where
the vehicle yaw, the arm slew and the wrist roll axes all align with the vertical (the singular region of
Sec. IV-E). The path is generated on the detected pipe (350 mm, offset towards the robot) and so lies
inside the real one (500 mm): contact always occurs.

Options: ``--no-locking`` drops Algorithm 1, ``--no-feedforward`` drops the wrench of eq 3, ``--quick`` runs
a smaller rectangle (the shortened run of the tests).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, least_squares

import aeroqp as aq
from aeroqp import _core, models, progress
from aeroqp.errors import BoundsError
from aeroqp.force import AdmittanceModel, AdmittanceParams, feedforward_wrench
from aeroqp.planning.pipe_path import Pipe, PipePath, rectangle_vertices
from aeroqp.plants.underwater import (
    ArmParams,
    ContactParams,
    UnderwaterPlant,
    VehicleParams,
    body_rates,
    euler_rates,
    rotation_zyx,
)
from aeroqp.scenarios import ScenarioResult, register

# --- seed 002 numbers ---------------------------------------------------------------------------------------
REAL_PIPE_DIAMETER_M = 0.5
"""The PVC pipe of the test rig (seed 002 Sec. V-A, Fig. 4)."""
DETECTED_PIPE_DIAMETER_M = 0.35
"""Diameter the path assumes (seed 002 Fig. 4), so that contact always occurs (Sec. V-C)."""
PIPE_LENGTH_M = 2.0
"""Section of pipe on the rig (seed 002 Sec. V-A)."""
DESIRED_FORCE_N = 8.0
"""Desired contact force along z of {E} (seed 002 Sec. V-C, Fig. 5)."""
LOCK_EPSILON = 0.95
"""Threshold of Algorithm 1 on the main-task Jacobian entries (seed 002 Sec. IV-E, "epsilon ~ 0.95")."""
FEEDFORWARD_MASK = np.array([1.0, 1.0, 1.0, 0.0, 1.0, 1.0])
"""Wrench axes of eq 3 the GIRONA500 thrusters can produce: surge, sway, heave, yaw and, from its two vertical
thrusters, pitch; no roll (seed 002 Sec. V-A)."""

# --- chosen here (the paper gives no number) ----------------------------------------------------------------
CONTROL_PERIOD_S = 0.05
"""Kinematic control, force control and F/T sampling period (20 Hz; plausible for the GIRONA500 stack)."""
PLANT_STEP_S = 0.005
"""Integration step of the plant."""
HEADING_RAD = np.deg2rad(60.0)
"""Nominal vehicle yaw in the world (NED) frame, facing the pipe. Algorithm 1 compares raw entries of the
world-aligned Jacobian with epsilon: heading along a world axis would make the always-parallel shoulder and
elbow axes (both along the vehicle y axis) exceed epsilon in an angular row and lock one of them for the
whole run; at 60 deg only the vertical row, where yaw, slew and wrist roll align over the pipe top, does."""
PIPE_DEPTH_M = 3.0
"""Depth of the real pipe axis below the world origin (NED z)."""
DETECTION_OFFSET_M = np.array([0.03, 0.0, 0.0])
"""Error of the detected pipe centre in the vehicle-heading frame [forward, starboard, down]: 3 cm towards
the far side, "mainly in the distance between robot and pipe" (seed 002 Fig. 4)."""
PATH_L_HALF_M = 0.25
PATH_PHI_HALF_RAD = np.deg2rad(40.0)
"""Half-sizes of the rectangle in (l_p, phi_p) centred on the pipe top (seed 002 Fig. 4 gives no size)."""
QUICK_L_HALF_M = 0.03
QUICK_PHI_HALF_RAD = np.deg2rad(25.0)
"""The smaller rectangle of ``--quick``; it still crosses the top twice and leaves the aligned region."""
PATH_SPEED_M_S = 0.01
"""Cruise speed along the path (slow: the arm is "powerful but slow", Sec. V-A)."""
CORNER_RAMP_M = 0.03
CORNER_MIN_SPEED_RATIO = 0.1
"""The speed ramps down to CORNER_MIN_SPEED_RATIO * speed over CORNER_RAMP_M of arc length on each side
of a vertex of the piecewise-linear path."""
TRACKING_TOLERANCE_M = 0.02
"""The reference advances at full speed while the tangential end-effector error is below this, slows down
linearly up to twice this and waits above: a robot that cannot follow stops the path (stuck time)."""
APPROACH_CLEARANCE_M = 0.02
APPROACH_SPEED_M_S = 0.005
"""The tool starts on the normal of the first stiff path point, APPROACH_CLEARANCE_M outside the real pipe;
the stiff target moves from there onto that point at APPROACH_SPEED_M_S (a slow approach, no bounce)."""
TOUCH_THRESHOLD_N = 1.0
"""Measured force magnitude taken as the first touch."""
FORCE_SET_DELAY_S = 5.0
PATH_START_DELAY_S = 15.0
"""After the first touch: the desired force is set FORCE_SET_DELAY_S later (the paper waits "until the system
stabilised"), the path starts PATH_START_DELAY_S later."""
EE_GAIN = 0.5
"""K of eq 16 for the end-effector configuration task, 1/s."""
YAW_GAIN = 0.5
"""K of eq 16 for the vehicle yaw task, 1/s."""
JOINT_LIMIT_ALPHA_RAD = 0.05
JOINT_LIMIT_DELTA_RAD = 0.10
JOINT_LIMIT_GAIN = 1.0
"""Activation / deactivation margins of eq 18 (delta > alpha, as required) and the eq 16 gain of an active
joint-limit row (1/s)."""
LOCK_GAIN = 1.0
"""Gain of the nominal lock tasks injected by Algorithm 1, 1/s."""
DLS_LAMBDA_MAX = 0.05
DLS_SIGMA_THRESHOLD = 0.05
"""Variable damping of the weighted DLS (Sec. IV-E): lambda rises to DLS_LAMBDA_MAX as the smallest singular
value of a projected task drops below DLS_SIGMA_THRESHOLD."""
DLS_METRIC = np.array([10.0, 10.0, 10.0, 10.0, 1.0, 1.0, 1.0, 1.0])
"""Weights of the weighted DLS on [x, y, z, yaw, q1..q4] rates: vehicle motion costs more than arm motion, so
the arm takes the small, fast corrections (the vehicle velocity control is the slow part, Sec. III-B)."""
COMPENSATE_PASSIVE_MOTION = False
"""Feed the measured pitch and roll rates to the solver as drift (seed 000 eq 12). Seed 002's controller
does not; here it destabilises the pitch-contact coupling through the slow heave loop (measured on the
``--quick`` run: force RMS error 14 N, contact on 65 % of the time), so it is off."""
ADMITTANCE = AdmittanceParams(
    mass=[10.0, 10.0, 5.0, 1.0, 1.0, 1.0],
    damping=[600.0, 600.0, 150.0, 20.0, 20.0, 20.0],
    stiffness=[2000.0, 2000.0, 60.0, 100.0, 100.0, 100.0],
    stiffness_gain=[0.0, 0.0, 30.0, 0.0, 0.0, 0.0],
    stiffness_min=[1.0] * 6,
    stiffness_max=[1e4] * 6,
)
"""Impedance of eq 1-2 on [x y z | roll pitch yaw] of {E_d}. The paper tuned them in trials and gives no
values; here: compliant and self-adjusting (eq 2) along the tool axis z only, stiff across it and in
rotation, so friction and detection misalignment barely move the compliant frame sideways."""
FEEDFORWARD_FRACTION = 0.9
"""Fraction of the eq 3 wrench sent to the thrusters ("only a fraction of (3) is used", Sec. III-B)."""
SETTLE_AFTER_PATH_START_S = 0.0
"""The force error is scored from the start of the path (the force has settled since it was set)."""
HOLD_AT_END_S = 2.0
"""The run goes on this long after the path end is reached."""
DEFAULT_DURATION_S = 300.0
"""Time budget; a run that has not finished the path by then reports path_completed = False."""



@dataclass
class _Geometry:
    real: Pipe
    path: PipePath
    standoff: float
    zeta0: np.ndarray


def _geometry(robot, quick: bool) -> _Geometry:
    """Real and detected pipes, the stiff path and a start configuration APPROACH_CLEARANCE_M outside the real
    pipe on the normal of the path start."""
    heading = np.array([np.cos(HEADING_RAD), np.sin(HEADING_RAD), 0.0])
    starboard = np.array([-np.sin(HEADING_RAD), np.cos(HEADING_RAD), 0.0])
    up = np.array([0.0, 0.0, -1.0])  # NED world
    center = np.array([0.0, 0.0, PIPE_DEPTH_M])
    real = Pipe(center=center, axis=starboard, vertical=up, radius=REAL_PIPE_DIAMETER_M / 2, length=PIPE_LENGTH_M)
    offset_world = np.column_stack([heading, starboard, -up]) @ DETECTION_OFFSET_M
    # detected axis pointing to port: phi_p > 0 then lies on the far side of the pipe (side = forward)
    detected = Pipe(center=center + offset_world, axis=-starboard, vertical=up,
                    radius=DETECTED_PIPE_DIAMETER_M / 2, length=PIPE_LENGTH_M)
    l_half, phi_half = (QUICK_L_HALF_M, QUICK_PHI_HALF_RAD) if quick else (PATH_L_HALF_M, PATH_PHI_HALF_RAD)
    # tool roll pi/2: the GIRONA500 tool frame has x forward when the tool points down (x_E across the pipe)
    path = PipePath(detected, rectangle_vertices(l_half, phi_half), speed=PATH_SPEED_M_S, tool_roll=np.pi / 2)
    T_start = path.pose(0.0)
    p0, z0 = T_start[:3, 3], T_start[:3, 2]
    # the standoff along -z_E at which the tool is APPROACH_CLEARANCE_M outside the real pipe
    standoff = brentq(lambda d: real.cylindrical(p0 - d * z0)[2] - real.radius - APPROACH_CLEARANCE_M, 0.0, 1.0)
    return _Geometry(real, path, standoff, _start_configuration(robot, p0 - standoff * z0, T_start[:3, :3]))


def _start_configuration(robot, p_goal: np.ndarray, R_goal: np.ndarray) -> np.ndarray:
    """zeta (level vehicle at HEADING_RAD) placing the tool at p_goal with attitude R_goal; the arm kept near a
    mid-range elbow-down posture (least squares, joint limits as bounds)."""
    q_mid = np.array([0.0, 0.3, -1.6, 0.0])

    def zeta_of(x):
        zeta = np.zeros(robot.n_dof)
        zeta[:3], zeta[3], zeta[6:] = x[:3], HEADING_RAD, x[3:]
        return zeta

    def residual(x):
        T = robot.ee_pose(zeta_of(x))
        R_err = R_goal.T @ T[:3, :3]
        rot = 0.5 * np.array([R_err[2, 1] - R_err[1, 2], R_err[0, 2] - R_err[2, 0], R_err[1, 0] - R_err[0, 1]])
        return np.concatenate([T[:3, 3] - p_goal, rot, 0.05 * (x[3:] - q_mid)])

    r_world_tip = robot.ee_pose(zeta_of(np.concatenate([np.zeros(3), q_mid])))[:3, 3]
    x0 = np.concatenate([p_goal - r_world_tip, q_mid])
    bounds = (np.concatenate([np.full(3, -np.inf), robot.lower]), np.concatenate([np.full(3, np.inf), robot.upper]))
    sol = least_squares(residual, x0, bounds=bounds)
    if np.linalg.norm(sol.fun[:6]) > 1e-3:
        raise BoundsError("no start configuration reaches the path start; check the scenario geometry")
    return zeta_of(sol.x)


class PipeInspectionController:
    """Force + task-priority kinematic control of the GIRONA500 (one call per control period).

    robot: the GIRONA500 VehicleManipulator; path: the stiff desired path; standoff: initial distance (m) of
    the stiff target from the path start, outwards along the surface normal, closed at APPROACH_SPEED_M_S;
    locking / feedforward: Algorithm 1 and the eq 3 wrench on or off.
    """

    def __init__(
        self, robot, path: PipePath, standoff: float, *, locking: bool = True, feedforward: bool = True
    ) -> None:
        self.robot = robot
        self.path = path
        self.feedforward = feedforward
        self.admittance = AdmittanceModel(ADMITTANCE)
        n_full = robot.n_dof
        self._ee = _core.EndEffectorConfiguration(robot, "ee", EE_GAIN)
        self._yaw = _core.VehicleYaw(robot, YAW_GAIN)
        self._yaw.set_reference(np.array([HEADING_RAD]))
        self._mom = _core.Manipulability(robot, "ee", 0.0)
        self._q_idx = np.arange(6, n_full)
        # decision variables: the actuated rates of zeta_dot, x, y, z, yaw and the four joints (Sec. V-A)
        self._actuated = [int(i) for i in robot.actuated_indices]
        self._vehicle_variable = [i < 6 for i in self._actuated]
        C = np.zeros((len(self._q_idx), n_full))
        C[np.arange(len(self._q_idx)), self._q_idx] = 1.0
        self._limits = aq.Inequality(C, -np.ones(C.shape[0]), np.ones(C.shape[0]), name="joint limits")
        self._yaw_task = aq.Equality(np.zeros((1, n_full)), np.zeros(1), name="vehicle yaw")
        self._ee_task = aq.Equality(np.zeros((6, n_full)), np.zeros(6), name="end-effector configuration")
        self._hqp = aq.HQP(
            len(self._actuated),
            backend="activation",  # seed 002 eq 12-14 with the eq 17-18 activations
            n_full=n_full,
            actuated=self._actuated,
            damping={"mode": "variable", "lambda_max": DLS_LAMBDA_MAX, "sigma_threshold": DLS_SIGMA_THRESHOLD},
            metric=DLS_METRIC,
            activation={"alpha": JOINT_LIMIT_ALPHA_RAD, "delta": JOINT_LIMIT_DELTA_RAD, "gain": JOINT_LIMIT_GAIN,
                        "dt": CONTROL_PERIOD_S},
        )
        self._hqp.add_level([self._limits])
        self._hqp.add_level([self._yaw_task])
        main = self._hqp.add_level([self._ee_task])
        self._hqp.configure(
            redundancy={"enabled": locking, "epsilon": LOCK_EPSILON, "main_level": main, "lock_gain": LOCK_GAIN}
        )
        self._lo_full = np.concatenate([np.full(4, -np.inf), robot.lower])
        self._hi_full = np.concatenate([np.full(4, np.inf), robot.upper])
        self._ee_frame = robot.frame_id("ee")
        self._sensor_frame = robot.frame_id("wrist")
        self.force_set = False
        self.s = 0.0
        self.s_dot = 0.0
        self.standoff = float(standoff)

    def stiff_target(self) -> np.ndarray:
        """Stiff desired end-effector pose: on the path, or on the approach to its start."""
        T = self.path.pose(self.s)
        T[:3, 3] -= self.standoff * T[:3, 2]
        return T

    def _stiff_twist(self) -> np.ndarray:
        twist = self.path.twist(self.s, self.s_dot)
        if self.standoff > 0.0:
            twist[:3] += APPROACH_SPEED_M_S * self.path.pose(self.s)[:3, 2]
        return twist

    def _advance_path(self, e_tangential: float) -> None:
        """Moves the path reference by one period: corner ramps and the tracking-error gate."""
        cum = self.path.vertex_arc_lengths
        k = int(np.clip(np.searchsorted(cum, self.s, side="right") - 1, 0, len(cum) - 2))
        to_vertex = min(self.s - cum[k], cum[k + 1] - self.s)
        ramp = min(1.0, max(CORNER_MIN_SPEED_RATIO, to_vertex / CORNER_RAMP_M))
        gate = float(np.clip(2.0 - e_tangential / TRACKING_TOLERANCE_M, 0.0, 1.0))
        self.s_dot = self.path.speed * ramp * gate
        self.s = min(self.s + self.s_dot * CONTROL_PERIOD_S, self.path.length)
        if self.s >= self.path.length:
            self.s_dot = 0.0

    def step(self, zeta: np.ndarray, zeta_u_dot: np.ndarray, h_sensor: np.ndarray, following: bool) -> dict:
        """One control period from the measured configuration, passive pitch/roll rates and F/T reading.

        Returns the vehicle body-velocity reference (6,), joint speed commands (n_arm,), the feed-forward
        wrench (6,) and what the figure and metrics need.
        """
        robot = self.robot
        robot.update(zeta)
        T_world_ee = robot.core_data.frame_pose(self._ee_frame)
        T_world_s = robot.core_data.frame_pose(self._sensor_frame)
        # F/T sensor wrench -> about the tool tip, in the axes of the stiff desired frame {E_d}
        R_ws = T_world_s[:3, :3]
        f_world = R_ws @ h_sensor[:3]
        tau_world = R_ws @ h_sensor[3:] - np.cross(T_world_ee[:3, 3] - T_world_s[:3, 3], f_world)
        T_world_ed = self.stiff_target()
        R_wd = T_world_ed[:3, :3]
        h_ee = np.concatenate([R_wd.T @ f_world, R_wd.T @ tau_world])
        h_desired = np.zeros(6)
        if self.force_set:
            h_desired[2] = -DESIRED_FORCE_N  # the pipe pushes the tool back along -z of {E_d}
        self.admittance.step(h_ee, h_desired, CONTROL_PERIOD_S, adapt=self.force_set)
        T_world_c = self.admittance.compliant_pose(T_world_ed)
        e_pos = T_world_c[:3, 3] - T_world_ee[:3, 3]
        e_tan = float(np.linalg.norm(e_pos - (e_pos @ T_world_c[:3, 2]) * T_world_c[:3, 2]))
        self.standoff = max(self.standoff - APPROACH_SPEED_M_S * CONTROL_PERIOD_S, 0.0)
        if following:
            self._advance_path(e_tan)
        T_world_ed = self.stiff_target()
        R_wd = T_world_ed[:3, :3]
        T_world_c = self.admittance.compliant_pose(T_world_ed)
        twist = self.admittance.compliant_twist(R_wd, self._stiff_twist())

        data = robot.core_data
        self._ee.set_target(T_world_c, twist)
        for task in (self._ee, self._yaw, self._mom):
            task.update(data)
        q = zeta[6:]
        dt = CONTROL_PERIOD_S
        # seed 002 eq 17-18 are applied by the solver's activation backend to these velocity bounds
        self._limits.update(lower=(robot.lower - q) / dt, upper=(robot.upper - q) / dt)
        self._yaw_task.update(A=self._yaw.jacobian, b=self._yaw.target_velocity)
        self._ee_task.update(A=self._ee.jacobian, b=self._ee.target_velocity)
        self._hqp.set_joint_state(zeta[self._actuated], self._lo_full, self._hi_full, vehicle=self._vehicle_variable)
        self._hqp.set_unactuated_velocity(zeta_u_dot if COMPENSATE_PASSIVE_MOTION else np.zeros(2))
        x = self._hqp.solve()
        res = self._hqp.results

        R_wb = rotation_zyx(*zeta[3:6])
        nu_ref = np.zeros(6)
        nu_ref[:3] = R_wb.T @ x[:3]
        nu_ref[3:] = body_rates(zeta[4], zeta[5], np.array([x[3], zeta_u_dot[0], zeta_u_dot[1]]))
        wrench_ff = np.zeros(6)
        if self.feedforward and self.force_set:
            r_body_ee = R_wb.T @ (T_world_ee[:3, 3] - zeta[:3])
            f_world_d = R_wd @ np.array([0.0, 0.0, DESIRED_FORCE_N])
            wrench_ff = feedforward_wrench(R_wb, f_world_d, r_body_ee, FEEDFORWARD_FRACTION, FEEDFORWARD_MASK)
        return {
            "nu_ref": nu_ref,
            "qdot_ref": x[4:],
            "wrench_ff": wrench_ff,
            "T_world_ee": T_world_ee,
            "T_world_ed": T_world_ed,
            "T_world_c": T_world_c,
            "force_measured_n": -h_ee[2],
            "tangential_error_m": e_tan,
            "locked": list(res.locked),
            "limits_active": np.asarray(res.active)[: len(self._q_idx)].copy(),
            "manipulability": float(self._mom.value[0]),
        }


@register(
    "girona-pipe",
    "seed 002 pipe inspection: GIRONA500 adaptive admittance force control in a task-priority hierarchy",
    options={
        "no-locking": "without the automatic redundancy reduction of Algorithm 1",
        "no-feedforward": "without the feed-forward thrust wrench of eq 3",
        "quick": "a smaller rectangle around the pipe top (the shortened run of the tests)",
    },
)
def run(
    seed: int = 0,
    duration: float | None = None,
    no_locking: bool = False,
    no_feedforward: bool = False,
    quick: bool = False,
) -> ScenarioResult:
    """Runs the mission (``duration`` s at most, default DEFAULT_DURATION_S) and returns its metrics:

    force_rms_err_n / force_rms_err_measured_n / force_max_abs_err_n: true (plant) / measured (F/T) contact
    force along z_E minus the desired 8 N, over the path (after the force has settled); contact_fraction:
    share of control periods in contact after the first touch; max_penetration_m; joint_limit_violations:
    periods with a joint outside its limits; joint_limit_activations (eq 18 rising edges); locking_events
    (DOF newly locked by Algorithm 1) and max_locked_dof; min_manipulability (eq 21); path_completed,
    path_length_m, path_time_s, stuck_time_s (path reference held by the tracking gate);
    aligned_joint_travel_rad / max_aligned_joint_speed_rad_s of slew + wrist roll (what locking prevents);
    first_touch_s; sim_time_s. Series for the figure are keyed by name, ``t`` in s.
    """
    duration = DEFAULT_DURATION_S if duration is None else float(duration)
    if not duration > 0.0:
        raise BoundsError(f"duration must be > 0 s, got {duration}")
    robot = models.load("girona500")
    geo = _geometry(robot, quick)
    plant = UnderwaterPlant(
        models.load("girona500"), geo.real, geo.zeta0, models.module("girona500").GRAVITY,
        vehicle=VehicleParams(), arm=ArmParams(), contact=ContactParams(), dt=PLANT_STEP_S, seed=seed,
    )
    ctrl = PipeInspectionController(robot, geo.path, geo.standoff, locking=not no_locking,
                                    feedforward=not no_feedforward)
    log: dict[str, list] = {k: [] for k in (
        "t", "s", "force_n", "force_measured_n", "stiffness", "penetration_m", "manipulability", "n_locked",
        "q", "p_ee", "p_stiff", "qdot", "following", "tangential_error_m", "limits_active", "phi_rad",
        "tool_tilt_rad")}
    t_touch = t_path = t_done = None
    prev_locked: set[int] = set()
    locking_events = 0
    n_steps = int(round(duration / CONTROL_PERIOD_S))
    for _ in progress.steps(n_steps, "girona-pipe"):
        t = plant.time
        following = t_path is not None
        h_sensor = plant.sensor_reading()
        zeta = plant.zeta.copy()
        zeta_u_dot = euler_rates(zeta[4], zeta[5], plant.nu[3:])[1:]
        out = ctrl.step(zeta, zeta_u_dot, h_sensor, following)
        if t_touch is None and np.linalg.norm(h_sensor[:3]) > TOUCH_THRESHOLD_N:
            t_touch = t
        if t_touch is not None and t >= t_touch + FORCE_SET_DELAY_S:
            ctrl.force_set = True
        if t_path is None and t_touch is not None and t >= t_touch + PATH_START_DELAY_S:
            t_path = t
        at_end = following and ctrl.s >= geo.path.length
        if t_done is None and at_end and out["tangential_error_m"] < TRACKING_TOLERANCE_M:
            t_done = t
        locked = set(out["locked"])
        locking_events += len(locked - prev_locked)
        prev_locked = locked
        T_ee = out["T_world_ee"]
        log["t"].append(t)
        log["s"].append(ctrl.s)
        log["force_n"].append(float(-plant.contact_wrench_world[:3] @ T_ee[:3, 2]))
        log["force_measured_n"].append(out["force_measured_n"])
        log["stiffness"].append(ctrl.admittance.stiffness[2])
        log["penetration_m"].append(plant.penetration)
        log["manipulability"].append(out["manipulability"])
        log["n_locked"].append(len(locked))
        log["q"].append(zeta[6:].copy())
        log["qdot"].append(plant.qdot.copy())
        log["p_ee"].append(T_ee[:3, 3].copy())
        log["p_stiff"].append(out["T_world_ed"][:3, 3].copy())
        log["following"].append(following)
        log["tangential_error_m"].append(out["tangential_error_m"])
        log["limits_active"].append(out["limits_active"])
        log["phi_rad"].append(geo.real.cylindrical_unchecked(T_ee[:3, 3])[1])
        log["tool_tilt_rad"].append(float(np.arccos(np.clip(T_ee[2, 2], -1.0, 1.0))))  # z_E from NED down
        plant.step(out["nu_ref"], out["qdot_ref"], out["wrench_ff"], duration=CONTROL_PERIOD_S)
        if t_done is not None and t >= t_done + HOLD_AT_END_S:
            break
    series = {k: np.asarray(v) for k, v in log.items()}
    metrics = _metrics(series, robot, t_touch, t_path, t_done, locking_events, plant.time)
    metrics.update(locking=not no_locking, feedforward=not no_feedforward, quick=quick, seed=seed)
    return ScenarioResult(
        "girona-pipe", metrics, series, plot=lambda path: _plot(path, series, geo, robot, metrics)
    )


def _metrics(series, robot, t_touch, t_path, t_done, locking_events, sim_time) -> dict:
    t = series["t"]
    touched = t >= t_touch if t_touch is not None else np.zeros(t.size, bool)
    scored = series["following"] & (t >= (t_path or 0.0) + SETTLE_AFTER_PATH_START_S)
    if t_done is not None:
        scored &= t <= t_done
    err = series["force_n"][scored] - DESIRED_FORCE_N
    err_meas = series["force_measured_n"][scored] - DESIRED_FORCE_N
    q = series["q"]
    violations = int(np.count_nonzero(np.any((q < robot.lower) | (q > robot.upper), axis=1)))
    active = series["limits_active"] != 0
    activations = int(np.count_nonzero(active[1:] & ~active[:-1]) + np.count_nonzero(active[0]))
    aligned = [robot.joint_names.index("slew"), robot.joint_names.index("wrist_roll")]
    following = series["following"]
    stuck = following & (series["s"] < series["s"][-1]) & (np.diff(series["s"], prepend=series["s"][0]) == 0.0)
    return {
        "force_rms_err_n": float(np.sqrt(np.mean(err**2))) if err.size else float("nan"),
        "force_rms_err_measured_n": float(np.sqrt(np.mean(err_meas**2))) if err_meas.size else float("nan"),
        "force_max_abs_err_n": float(np.max(np.abs(err))) if err.size else float("nan"),
        "contact_fraction": float(np.mean(series["penetration_m"][touched] > 0.0)) if touched.any() else 0.0,
        "max_penetration_m": float(series["penetration_m"].max()),
        "joint_limit_violations": violations,
        "joint_limit_activations": activations,
        "locking_events": int(locking_events),
        "max_locked_dof": int(series["n_locked"].max()),
        "min_manipulability": float(series["manipulability"].min()),
        "path_completed": t_done is not None,
        "path_length_m": float(series["s"].max()),
        "path_time_s": float((t_done if t_done is not None else sim_time) - (t_path or sim_time)),
        "stuck_time_s": float(np.count_nonzero(stuck) * CONTROL_PERIOD_S),
        "aligned_joint_travel_rad": float(np.sum(np.abs(np.diff(q[:, aligned], axis=0)))),
        "max_aligned_joint_speed_rad_s": float(np.max(np.abs(series["qdot"][:, aligned]))),
        "first_touch_s": float(t_touch) if t_touch is not None else float("nan"),
        "sim_time_s": float(sim_time),
    }


def _plot(path: str, series, geo: _Geometry, robot, metrics) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = series["t"]
    fig = plt.figure(figsize=(14, 11))
    ax = fig.add_subplot(3, 2, 1, projection="3d")
    for pipe, colour in ((geo.real, "0.6"), (geo.path.pipe, "salmon")):
        phis = np.linspace(-np.pi / 2, np.pi / 2, 40)
        for l_p in (-0.3, 0.0, 0.3):
            ring = np.array([pipe.surface_point(l_p, phi) for phi in phis])
            ax.plot(*ring.T, color=colour, lw=0.6)
    ax.plot(*series["p_stiff"].T, "r", lw=1.2, label="stiff desired path (350 mm pipe)")
    ax.plot(*series["p_ee"][t >= metrics["first_touch_s"]].T, "b", lw=1.0, label="actual path (500 mm pipe)")
    ax.invert_zaxis()
    ax.set_title("end-effector path (Fig. 4), NED")
    ax.legend(fontsize=7)
    ax = fig.add_subplot(3, 2, 2)
    ax.plot(t, series["force_measured_n"], "b", lw=0.6, label="measured (F/T)")
    ax.plot(t, series["force_n"], "c", lw=0.8, label="true contact")
    desired = np.where(t >= metrics["first_touch_s"] + FORCE_SET_DELAY_S, DESIRED_FORCE_N, np.nan)
    ax.plot(t, desired, "r", label="desired")
    ax.set_ylabel("force along z_E [N]")
    ax.set_title(f"contact force (Fig. 5): RMS error {metrics['force_rms_err_n']:.2f} N on the path")
    ax.legend(fontsize=7)
    ax = fig.add_subplot(3, 2, 3)
    ax.plot(t, series["stiffness"], "b")
    ax.set_ylabel("K_S along z_E [N/m]")
    ax.set_title("self-adjusting stiffness (Fig. 6, eq 2)")
    ax = fig.add_subplot(3, 2, 4)
    ax.plot(t, series["manipulability"], "b", label="MOM (eq 21)")
    ax.set_ylabel("manipulability")
    ax2 = ax.twinx()
    ax2.step(t, series["n_locked"], "r", where="post", label="locked DOF")
    ax2.set_ylabel("locked DOF", color="r")
    ax2.set_ylim(-0.1, max(2.5, series["n_locked"].max() + 0.5))
    ax.set_title(f"redundancy reduction (Fig. 7): {metrics['locking_events']} locking events")
    ax = fig.add_subplot(3, 2, 5)
    for j, name in enumerate(robot.joint_names):
        line = ax.plot(t, series["q"][:, j], lw=1.0, label=name)[0]
        ax.axhline(robot.lower[j], color=line.get_color(), ls="--", lw=0.6)
        ax.axhline(robot.upper[j], color=line.get_color(), ls="--", lw=0.6)
    ax.set_ylim(-2.5, 1.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("q [rad]")
    ax.set_title(f"joints and limits (Fig. 8): {metrics['joint_limit_violations']} violations")
    ax.legend(fontsize=7, ncol=2)
    ax = fig.add_subplot(3, 2, 6)
    ax.plot(t, 1000 * series["penetration_m"], "b", label="penetration [mm]")
    ax.plot(t, 100 * series["s"], "g", label="path arc length [cm]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=7)
    ax.set_title(f"contact on {100 * metrics['contact_fraction']:.1f} % after the first touch; "
                 f"path {'completed' if metrics['path_completed'] else 'NOT completed'}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
