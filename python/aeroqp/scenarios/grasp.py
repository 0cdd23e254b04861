"""Scenario ``grasp``: seed 001's aerial grasp, planned around two obstacles and executed under disturbance.

The octocopter hovers with the target's tag in view (the approach phase of seed 001 Sec. 7.3 is over). At
``observe_s`` the target pose T_a^b(0) is read from the camera (eq 9), the grasp pose is solved by the
closed-form IK (eq 5-8) and the two-stage quintic trajectory is planned with NSGA-II around the obstacle
cloud (eq 10-17). While the arm executes it, the wind shakes the vehicle, the target may drift, the visual
tracking PD turns the camera and the vehicle (eq 18-19), the trajectory is compensated every T2 from the
latest detection (eq 20-22) and followed by the time-differential filter (eq 23). The gripper closes at
t_g + ``close_after_s``; the grasp succeeds when the target's grasp point is inside the gripper's tolerance
box and no link touched an obstacle. Each run also executes the same plan without compensation (unless
``no_compensation`` is set, which runs only that) to report what compensation buys. With ``moving_target``
(not from seed 001) the target is relocated by 10-18 cm during the approach; the relocation is detected
through the camera and each execution re-plans from a warm start, from the moving state of the trajectory it
follows, and switches to the new trajectory (see :class:`GraspScenarioParams`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from aeroqp import progress
from aeroqp.errors import BoundsError
from aeroqp.models import grasp_arm, grasp_octocopter
from aeroqp.planning.clearance import PlanarLinkClearance, segment_point_distance
from aeroqp.planning.grasp_planner import GraspPlan, GraspPlanningProblem, NSGA2Settings, plan
from aeroqp.plants.grasp import GraspPlant, GraspPlantParams
from aeroqp.plants.multirotor import WindGust
from aeroqp.scenarios import ScenarioResult, register
from aeroqp.vision.camera import PitchCameraRig, invert_pose
from aeroqp.vision.compensation import TrajectoryCompensator
from aeroqp.vision.following import FOLLOW_RATE_HZ, T1_S, T2_S, TimeDifferentialFilter
from aeroqp.vision.tracking import VisualTrackingPD

# The gripper frame at the grasp in the tag frame (tag: x right, y down, z into the tag as seen by the
# camera): approach a along the tag's z, n up (-y_tag), o = x_tag; the grasp point is 1 cm behind the tag
# (a tag on the front of a 2 cm stem). Chosen: seed 001 only says the object is grasped horizontally.
T_TARGET_GRASP = np.array(
    [[0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.01], [0.0, 0.0, 0.0, 1.0]]
)


@dataclass(frozen=True)
class GraspScenarioParams:
    """Scenario parameters with their sources (lengths m, angles rad, times s).

    start_ee_base, target_ee_base: gripper positions in the arm plane (base x0, y0) at the start and at the
    grasp, seed 001 Fig. 7 ((0.0, -0.19) -> (0.27, -0.16)), the gripper horizontal (seed 001 Sec. 7.1).
    start_solution: which IK solution is the start (1: eq 7, the elbow folded back behind the arm base).
    obstacles: two boxes (centre, size) in the arm base frame, chosen: one under the direct forward motion
    (a ledge below the target) that the gripper must rise over, one above the approach (a branch).
    d_safe: safety distance of eq 16 (seed 001 gives none; 6 cm covers the 1 cm link half-thickness and
    most of the hovering error). link_radius: half-thickness of the links (contact when nearer).
    Trial randomisation (``jitter`` entries): target position and heading, obstacle positions, wind,
    target drift; the wind sigma range makes the vehicle shake by 2-8 cm peak over a trial (median 4 cm),
    as in seed 001 Sec. 7.3 ("shook with a maximum magnitude of approximately 8 cm").
    Gripper tolerance (half-widths in the gripper frame): 2.5 cm along the approach axis a (jaw depth),
    2 cm between the jaws (o), 3 cm along n (the stem length below the mushroom cap); chosen.
    Timing: observe at 0.5 s, plan within the 1.0 s budget (the simulation waits exactly that long), close
    the gripper 0.5 s after t_g (2.5 execution times T1 of eq 23).
    Moving target (option ``moving_target``; not from seed 001, which only says a warm start allows fast
    re-planning, all numbers chosen): ``relocation_after_s`` after the arm starts, the target is moved by
    ``relocation_m`` in the arm plane along a heading ``relocation_heading_rad`` (measured from x0: pi is
    back toward the vehicle; the only directions in which the moved grasp pose of this arm stays reachable
    and farther than d_safe from both obstacles), smoothly over ``relocation_duration_s`` (a quintic step),
    e.g. the object pulled back on its branch. The relocation is detected through the camera (eq 9) and the
    vehicle pose: ``relocation_detections`` consecutive detections whose world position is more than
    ``relocation_threshold_m`` from where the plan expects the target (above the 2 x 2 cm peak-to-peak drift
    plus noise) and within ``relocation_settle_m`` of each other (the move is over). Those detections are
    not used by the compensation. The arm then re-plans (warm start) from the state its trajectory will have
    ``replan_budget_s`` later (the issue's 0.2 s re-plan goal; the simulation waits that long) and switches
    to the new trajectory there; at most ``max_replans`` re-plans per execution.
    """

    hover_world: tuple[float, float, float] = (0.0, 0.0, 1.5)
    start_ee_base: tuple[float, float] = (0.0, -0.19)
    target_ee_base: tuple[float, float] = (0.27, -0.16)
    target_jitter_m: tuple[float, float, float] = (0.02, 0.02, 0.01)
    target_heading_jitter_rad: float = 0.08
    start_solution: int = 1
    obstacles: tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...] = (
        ((0.09, -0.295, 0.0), (0.06, 0.06, 0.10)),
        ((0.17, -0.04, 0.0), (0.06, 0.05, 0.10)),
    )
    obstacle_jitter_m: float = 0.01
    obstacle_spacing_m: float = 0.01
    d_safe_m: float = 0.06
    link_radius_m: float = 0.01
    wind_sigma_mps: tuple[float, float] = (0.4, 1.0)
    wind_tau_s: float = 1.5
    drift_amplitude_m: tuple[float, float] = (0.0, 0.02)
    drift_frequency_hz: tuple[float, float] = (0.05, 0.3)
    tolerance_m: tuple[float, float, float] = (0.03, 0.02, 0.025)  # (n, o, a)
    observe_s: float = 0.5
    planning_budget_s: float = 1.0
    close_after_s: float = 0.5
    relocation_m: tuple[float, float] = (0.10, 0.18)
    relocation_heading_rad: tuple[float, float] = (np.pi - 0.15, np.pi + 0.15)
    relocation_after_s: tuple[float, float] = (0.2, 0.5)
    relocation_duration_s: float = 0.3
    relocation_threshold_m: float = 0.06
    relocation_settle_m: float = 0.01
    relocation_detections: int = 3
    replan_budget_s: float = 0.2
    max_replans: int = 2


PARAMS = GraspScenarioParams()


def box_points(centre: np.ndarray, size: np.ndarray, spacing: float) -> np.ndarray:
    """Points on the surface of an axis-aligned box (N, 3), about ``spacing`` apart (m)."""
    axes = [np.linspace(c - s / 2, c + s / 2, max(2, int(round(s / spacing)) + 1)) for c, s in zip(centre, size,
                                                                                                     strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    on_face = np.zeros(len(grid), dtype=bool)
    for k, ax in enumerate(axes):
        on_face |= (grid[:, k] == ax[0]) | (grid[:, k] == ax[-1])
    return grid[on_face]


def _translation(p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _rot_z(angle: float) -> np.ndarray:
    T = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


@dataclass
class _Trial:
    """Everything random about one trial, drawn from its seed."""

    T_world_target0: np.ndarray
    drift_dir: np.ndarray
    drift_amp: float
    drift_freq: float
    drift_phase: float
    obstacles_world: np.ndarray
    wind_sigma: float
    wind_seed: int
    camera_seed: int
    relocation_world: np.ndarray = field(default_factory=lambda: np.zeros(3))  # (3,) m, zero: no relocation
    relocation_start_s: float = np.inf
    relocation_duration_s: float = 1.0

    def T_world_target(self, t: float) -> np.ndarray:
        d = self.drift_amp * np.sin(2 * np.pi * self.drift_freq * t + self.drift_phase) - self.drift_amp * np.sin(
            self.drift_phase
        )
        tau = float(np.clip((t - self.relocation_start_s) / self.relocation_duration_s, 0.0, 1.0))
        step = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)  # rest-to-rest quintic step 0 -> 1
        return _translation(d * self.drift_dir + step * self.relocation_world) @ self.T_world_target0


def _draw_relocation(seed: int, trial: _Trial, P: GraspScenarioParams, T_world_base0: np.ndarray) -> _Trial:
    """The trial with a relocation of its target (moving_target), drawn from its own stream of ``seed`` so
    that the rest of the trial is the one without relocation. Retried (up to 20 draws) until the moved grasp
    pose, at both extremes of the drift, has an IK solution farther than d_safe + 5 mm from the obstacles
    (a relocation the arm can follow), else the last draw."""
    rng = np.random.default_rng([seed, 1])
    T_base_world = invert_pose(T_world_base0)
    obstacles_base = (T_base_world[:3, :3] @ trial.obstacles_world.T).T + T_base_world[:3, 3]
    clearance = PlanarLinkClearance.from_points(obstacles_base)
    drift_extremes = trial.drift_amp * (np.array([-1.0, 1.0]) - np.sin(trial.drift_phase))
    T_base_grasp = np.stack([T_base_world @ _translation(d * trial.drift_dir) @ trial.T_world_target0 @ T_TARGET_GRASP
                             for d in drift_extremes])
    for _ in range(20):
        heading, length = rng.uniform(*P.relocation_heading_rad), rng.uniform(*P.relocation_m)
        offset_base = length * np.array([np.cos(heading), np.sin(heading), 0.0])
        sol = grasp_arm.ik(grasp_arm.project_to_plane(_translation(offset_base) @ T_base_grasp))
        clear = clearance.link_clearance(grasp_arm.planar_points(sol.q[..., :3])) > P.d_safe_m + 0.005
        if np.all(np.any(sol.valid & clear, axis=-1)):
            break
    start = P.observe_s + P.planning_budget_s + rng.uniform(*P.relocation_after_s)
    return replace(trial, relocation_world=T_world_base0[:3, :3] @ offset_base, relocation_start_s=float(start),
                   relocation_duration_s=P.relocation_duration_s)


def _draw_trial(seed: int, P: GraspScenarioParams, T_world_base0: np.ndarray) -> _Trial:
    rng = np.random.default_rng(seed)
    jitter = rng.uniform(-1.0, 1.0, 3) * np.asarray(P.target_jitter_m)
    T_base_grasp = _translation(jitter) @ grasp_arm.planar_pose(*P.target_ee_base)
    T_world_grasp = T_world_base0 @ T_base_grasp
    heading = rng.uniform(-1.0, 1.0) * P.target_heading_jitter_rad
    T_world_grasp[:3, :3] = _rot_z(heading)[:3, :3] @ T_world_grasp[:3, :3]
    T_world_target0 = T_world_grasp @ invert_pose(T_TARGET_GRASP)
    clouds = []
    for centre, size in P.obstacles:
        c = np.asarray(centre) + rng.uniform(-1.0, 1.0, 3) * P.obstacle_jitter_m * np.array([1.0, 1.0, 0.0])
        clouds.append(box_points(c, np.asarray(size), P.obstacle_spacing_m))
    pts_base = np.vstack(clouds)
    obstacles_world = (T_world_base0[:3, :3] @ pts_base.T).T + T_world_base0[:3, 3]
    direction = rng.normal(size=3)
    return _Trial(
        T_world_target0=T_world_target0,
        drift_dir=direction / np.linalg.norm(direction),
        drift_amp=float(rng.uniform(*P.drift_amplitude_m)),
        drift_freq=float(rng.uniform(*P.drift_frequency_hz)),
        drift_phase=float(rng.uniform(0.0, 2 * np.pi)),
        obstacles_world=obstacles_world,
        wind_sigma=float(rng.uniform(*P.wind_sigma_mps)),
        wind_seed=int(rng.integers(2**31)),
        camera_seed=int(rng.integers(2**31)),
    )


def _new_plant(trial: _Trial, zeta0: np.ndarray, P: GraspScenarioParams, rig: PitchCameraRig) -> GraspPlant:
    wind = WindGust(np.zeros(3), trial.wind_sigma, P.wind_tau_s, np.random.default_rng(trial.wind_seed))
    p_vehicle_target = invert_pose(_translation(zeta0[:3])) @ trial.T_world_target0
    p_servo = invert_pose(rig.T_vehicle_servo0) @ p_vehicle_target[:, 3]
    tilt0 = float(np.arctan2(p_servo[2], p_servo[0]))
    return GraspPlant(zeta0, trial.T_world_target, np.random.default_rng(trial.camera_seed), wind=wind, rig=rig,
                      params=GraspPlantParams(), tilt0=tilt0)


@dataclass
class _Plan:
    """The outcome of the observation and planning step at ``observe_s``."""

    status: str
    grasp_plan: GraspPlan | None = None
    T_vehicle_target_0: np.ndarray | None = None
    obstacles_base: np.ndarray | None = None


@dataclass
class _Segment:
    """A trajectory the arm follows from t_start (s, absolute), planned in the plan frame: the vehicle frame at
    the first observation, T_world_plan (4, 4) (the re-plans keep it, so obstacles_base (N, 3) and the goal
    are expressed alike and the compensation of eq 20-22 stays continuous). T_plan_target_0 (4, 4): the target
    pose the trajectory was planned for (T_a^b(0) of eq 20); p_world_target_0 (3,): the same in the world."""

    t_start: float
    grasp_plan: GraspPlan
    T_world_plan: np.ndarray
    T_plan_target_0: np.ndarray
    obstacles_base: np.ndarray

    @property
    def p_world_target_0(self) -> np.ndarray:
        return (self.T_world_plan @ self.T_plan_target_0)[:3, 3]

    @property
    def t_end(self) -> float:
        """When the trajectory reaches its goal (s, absolute)."""
        return self.t_start + self.grasp_plan.t_g

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Planned angle, velocity, acceleration (4,) each at absolute time t (s); at rest at the goal after
        t_end (the arm holds there)."""
        theta, omega, alpha = (v[:, 0] for v in self.grasp_plan.joint_trajectory(np.array([t - self.t_start])))
        if t >= self.t_end:
            omega, alpha = np.zeros(4), np.zeros(4)
        return theta, omega, alpha


@dataclass
class _Execution:
    """Time series and outcome of one closed-loop execution; segments: the trajectories followed (the first
    plan, then one per re-plan), replans: one record per re-plan attempt (see :func:`_replan`)."""

    t: np.ndarray
    q: np.ndarray  # (S, 4) servo angles
    q_command: np.ndarray  # (S, 4) follower output
    grasp_error: np.ndarray  # (S, 3) grasp point in the gripper frame (n, o, a)
    shake: np.ndarray  # (S,) vehicle distance from its hover point
    clearance: np.ndarray  # (S,) executed obstacle-to-link distance
    success: bool
    reason: str
    error_at_close: np.ndarray
    compensation_failures: int
    segments: list[_Segment]
    replans: list[dict]


def _goal_angles(T_base_target: np.ndarray, obstacles_base: np.ndarray, q_now: np.ndarray,
                 P: GraspScenarioParams) -> np.ndarray | None:
    """Goal joint angles (4,) grasping the target at T_base_target (4, 4) by IK (eq 5-8), or None when no
    usable solution reaches the grasp pose."""
    T_base_goal = grasp_arm.project_to_plane(T_base_target @ T_TARGET_GRASP)
    sol = grasp_arm.ik(T_base_goal)  # eq 5-8
    # seed 001 Sec. 4: "the invalid solution is rejected if it conflicts the geometric constraints": here a
    # goal configuration nearer than d_safe to an obstacle; of the remaining ones the nearest to q_now.
    clearance = PlanarLinkClearance.from_points(obstacles_base).link_clearance(grasp_arm.planar_points(sol.q[:, :3]))
    usable = sol.valid & (clearance > P.d_safe_m)
    if not usable.any():
        return None
    step = np.where(usable, np.abs(sol.q - q_now).max(axis=-1), np.inf)  # servos do not wrap
    return sol.q[int(np.argmin(step))]


def _observe_and_plan(trial: _Trial, plant: GraspPlant, latest, zeta0: np.ndarray, P: GraspScenarioParams,
                      rig: PitchCameraRig, seed: int, settings: NSGA2Settings) -> _Plan:
    """Read T_a^b(0) from the latest detection (eq 9), solve the grasp pose by IK (eq 5-8) and plan."""
    if latest is None:
        return _Plan("target never detected")
    q_start = zeta0[6:]
    T_vehicle_target_0 = rig.T_vehicle_target(latest.tilt, latest.T_camera_target)  # eq 9
    # the obstacle cloud in the arm base frame, from the vehicle pose (motion capture in seed 001 Sec. 7)
    T_base_world = invert_pose(plant.T_world_vehicle() @ grasp_octocopter.T_VEHICLE_BASE)
    obstacles_base = (T_base_world[:3, :3] @ trial.obstacles_world.T).T + T_base_world[:3, 3]
    T_base_target = invert_pose(grasp_octocopter.T_VEHICLE_BASE) @ T_vehicle_target_0
    q_goal = _goal_angles(T_base_target, obstacles_base, q_start, P)
    if q_goal is None:
        return _Plan("grasp pose unreachable", T_vehicle_target_0=T_vehicle_target_0, obstacles_base=obstacles_base)
    problem = GraspPlanningProblem(q_start[:3], q_goal[:3], obstacles_base, P.d_safe_m)
    result = plan(problem, settings, seed=seed, q4_start=float(q_start[3]), q4_goal=float(q_goal[3]))
    status = "planned" if result.verification.limits_respected else "plan violates a constraint"
    return _Plan(status, result, T_vehicle_target_0, obstacles_base)


def _replan(segment: _Segment, T_plan_target: np.ndarray, t_switch: float, P: GraspScenarioParams,
            settings: NSGA2Settings, seed: int, cold: bool) -> tuple[dict, _Segment | None]:
    """Re-plan after a relocation: from the state segment's trajectory has at t_switch (s) to the target seen at
    T_plan_target (4, 4, plan frame), warm-started from segment's final population; the obstacles are the
    plan frame's. cold: also plan from scratch (not used, for comparison). Returns the record (status, times,
    objectives, verification, start state) and the new segment (None when the re-plan failed)."""
    theta, omega, alpha = segment.reference(t_switch)
    record: dict = {"t_switch_s": t_switch, "budget_s": P.replan_budget_s, "q_start": theta.tolist(),
                    "omega_start": omega.tolist(), "alpha_start": alpha.tolist()}
    T_base_target = invert_pose(grasp_octocopter.T_VEHICLE_BASE) @ T_plan_target
    q_goal = _goal_angles(T_base_target, segment.obstacles_base, theta, P)
    if q_goal is None:
        record["status"] = "moved grasp pose unreachable"
        return record, None
    problem = segment.grasp_plan.problem.replanned(theta[:3], omega[:3], alpha[:3], q_goal[:3], segment.obstacles_base)
    wrist = {"q4_start": float(theta[3]), "q4_goal": float(q_goal[3]), "q4_start_rate": float(omega[3]),
             "q4_start_accel": float(alpha[3])}
    warm = plan(problem, settings, seed=seed, warm_start=segment.grasp_plan, progress=False, **wrist)
    v = warm.verification
    record.update(status="re-planned" if v.limits_respected else "re-plan violates a constraint",
                  wall_time_s=warm.plan_time_s, generations=warm.generations, f1_s=warm.t_g,
                  f2_m=warm.arc_length_m, limits_respected=v.limits_respected, min_clearance_m=v.min_clearance_m)
    if cold:
        c = plan(problem, settings, seed=seed, progress=False, **wrist)
        record.update(cold_wall_time_s=c.plan_time_s, cold_generations=c.generations, cold_f1_s=c.t_g,
                      cold_f2_m=c.arc_length_m, cold_limits_respected=c.verification.limits_respected)
    if not v.limits_respected:
        return record, None
    return record, _Segment(t_switch, warm, segment.T_world_plan, T_plan_target, segment.obstacles_base)


def _execute(
    trial: _Trial,
    zeta0: np.ndarray,
    compensate: bool,
    P: GraspScenarioParams,
    rig: PitchCameraRig,
    duration: float | None,
    make_plan,
    replanning: NSGA2Settings | None = None,
    seed: int = 0,
    cold_replan: bool = False,
) -> tuple[_Execution, _Plan]:
    """Run the closed loop from t = 0. At ``observe_s`` ``make_plan(plant, latest_detection)`` returns the
    :class:`_Plan`; the arm starts it ``planning_budget_s`` later. replanning: the settings of re-plans after
    a detected relocation (None: never re-plan); seed: their NSGA-II seed (+ the re-plan index); cold_replan:
    also run a cold re-plan for comparison."""
    plant = _new_plant(trial, zeta0, P, rig)
    tracker = VisualTrackingPD()
    follower = TimeDifferentialFilter(4, T1_S)
    follower.command(0.0, plant.q, plant.q)
    t_exec = P.observe_s + P.planning_budget_s
    t_end = np.inf if duration is None else float(duration)
    planned: _Plan | None = None
    segments: list[_Segment] = []
    replans: list[dict] = []
    pending: _Segment | None = None
    compensator = None
    latest = None
    T_vehicle_target_seen = None  # the latest detection the compensation may use (eq 9)
    moved: list[np.ndarray] = []  # world positions of consecutive detections away from the planned target
    tilt_cmd, yaw_ref = plant.tilt, float(zeta0[3])
    steps_per_comp = int(round(T2_S * FOLLOW_RATE_HZ))
    hover = np.asarray(zeta0[:3])
    rec = {k: [] for k in ("t", "q", "q_command", "grasp_error", "shake", "clearance")}
    comp_failures, k = 0, 0
    q_cmd = plant.q
    t_close = np.inf
    shown = progress.bar(None, "grasp")  # the end (gripper closing) is known only once the plan is made
    while plant.t < min(t_close, t_end) - 1e-9:
        for det in plant.poll():
            latest = det
            theta_out, psi_out = tracker.update(*det.uv)  # eq 18-19
            tilt_cmd, yaw_ref = tilt_cmd + theta_out, yaw_ref + psi_out
            T_vehicle_target = rig.T_vehicle_target(det.tilt, det.T_camera_target)  # eq 9
            if not segments:
                T_vehicle_target_seen = T_vehicle_target
                continue
            active = segments[-1]
            T_world_target = plant.T_world_vehicle() @ T_vehicle_target  # vehicle pose: motion capture
            if np.linalg.norm(T_world_target[:3, 3] - active.p_world_target_0) <= P.relocation_threshold_m:
                T_vehicle_target_seen, moved = T_vehicle_target, []
                continue
            moved.append(T_world_target[:3, 3])
            recent = np.asarray(moved[-P.relocation_detections:])
            settled = len(recent) == P.relocation_detections and bool(
                np.all(np.linalg.norm(recent - recent[-1], axis=1) <= P.relocation_settle_m))
            if replanning is not None and pending is None and settled and len(replans) < P.max_replans:
                T_plan_target = invert_pose(active.T_world_plan) @ T_world_target
                record, pending = _replan(active, T_plan_target, plant.t + P.replan_budget_s, P, replanning,
                                          seed + 1 + len(replans), cold_replan)
                record["t_detect_s"] = plant.t
                record["relocation_seen_m"] = float(np.linalg.norm(T_world_target[:3, 3] - active.p_world_target_0))
                replans.append(record)
        if planned is None and plant.t >= P.observe_s - 1e-9:
            planned = make_plan(plant, latest)
            if planned.grasp_plan is None:
                break
            segments.append(_Segment(t_exec, planned.grasp_plan, plant.T_world_vehicle(), planned.T_vehicle_target_0,
                                     planned.obstacles_base))
            t_close = segments[-1].t_end + P.close_after_s
            compensator = TrajectoryCompensator(planned.T_vehicle_target_0)
        if pending is not None and plant.t >= pending.t_start - 1e-9:
            segments.append(pending)
            compensator = TrajectoryCompensator(pending.T_plan_target_0)
            T_world_target_0 = pending.T_world_plan @ pending.T_plan_target_0  # where the new plan expects it
            T_vehicle_target_seen = invert_pose(plant.T_world_vehicle()) @ T_world_target_0
            t_close, pending, moved = pending.t_end + P.close_after_s, None, []
        executing = bool(segments) and plant.t >= t_exec - 1e-9
        if executing and k % steps_per_comp == 0:
            q_plan = segments[-1].reference(plant.t)[0]
            q_target = q_plan
            if compensate and T_vehicle_target_seen is not None:
                q_target, ok = compensator.joint_targets(T_vehicle_target_seen, q_plan)  # eq 20-22
                comp_failures += not ok
            follower.command(plant.t, q_target, plant.q)  # eq 23 from the servo readings
        if executing:
            q_cmd = follower.output(plant.t)
        plant.step(q_cmd, tilt_cmd, yaw_ref)
        k += 1
        T_world_ee = plant.T_world_ee()
        p_grasp = (trial.T_world_target(plant.t) @ T_TARGET_GRASP)[:3, 3]
        links = plant.link_points_world()
        d = segment_point_distance(links[:-1, None, :], links[1:, None, :], trial.obstacles_world[None, :, :])
        rec["t"].append(plant.t)
        rec["q"].append(plant.q)
        rec["q_command"].append(q_cmd.copy())
        rec["grasp_error"].append(T_world_ee[:3, :3].T @ (p_grasp - T_world_ee[:3, 3]))
        rec["shake"].append(float(np.linalg.norm(plant.zeta[:3] - hover)))
        rec["clearance"].append(float(d.min()))
        shown.update()
    shown.close()
    series = {key: np.asarray(v) for key, v in rec.items()}
    error_close = series["grasp_error"][-1] if len(series["t"]) else np.full(3, np.inf)
    if planned is None or planned.grasp_plan is None:
        success, reason = False, planned.status if planned is not None else "duration ended before planning"
    elif plant.t < t_close - 1e-9:
        success, reason = False, "duration ended before the gripper closed"
    elif np.any(series["clearance"] < P.link_radius_m):
        success, reason = False, "a link touched an obstacle"
    elif not np.all(np.abs(error_close) <= np.asarray(P.tolerance_m)):
        success, reason = False, "target outside the gripper tolerance"
    else:
        success, reason = True, "grasped"
    execution = _Execution(
        **series, success=success, reason=reason, error_at_close=error_close, compensation_failures=comp_failures,
        segments=segments, replans=replans,
    )
    return execution, planned if planned is not None else _Plan("duration ended before planning")


def _start_state(P: GraspScenarioParams) -> np.ndarray:
    sol = grasp_arm.ik(grasp_arm.planar_pose(*P.start_ee_base))
    if not sol.valid[P.start_solution]:
        raise BoundsError(f"start_ee_base {P.start_ee_base}: IK solution {P.start_solution} is not valid")
    q_start = sol.q[P.start_solution]
    return np.concatenate([P.hover_world, np.zeros(3), q_start])


def _replan_metrics(run: _Execution, suffix: str = "") -> dict:
    """The re-planning metrics of one execution (keys end with suffix): count, wall times, the last re-plan's
    objectives and checks, the largest jump of the reference at a switch, and the cold comparison if run."""
    done = [r for r in run.replans if "wall_time_s" in r]
    out: dict = {f"replans_n{suffix}": len(run.replans),
                 f"replan_times{suffix}_s": [r["wall_time_s"] for r in done],
                 f"replan_status{suffix}": [r["status"] for r in run.replans]}
    if done:
        out[f"replan_time_max{suffix}_s"] = max(out[f"replan_times{suffix}_s"])
        # the simulation switches replan_budget_s after the detection; did the wall time fit in it?
        out[f"replan_within_budget{suffix}"] = all(r["wall_time_s"] <= r["budget_s"] for r in done)
        out[f"replan_limits_respected{suffix}"] = all(r["limits_respected"] for r in done)
        out[f"replan_min_clearance{suffix}_m"] = min(r["min_clearance_m"] for r in done)
    jumps = []
    for before, after in zip(run.segments[:-1], run.segments[1:], strict=True):
        a, b = before.reference(after.t_start), after.reference(after.t_start)
        jumps.append(max(float(np.abs(x - y).max()) for x, y in zip(a, b, strict=True)))
    if jumps:
        out[f"replan_start_jump_max{suffix}"] = max(jumps)  # rad, rad/s, rad/s^2: the largest of the three
    if done and suffix == "":
        last = done[-1]
        out.update(replan_generations_n=last["generations"], replan_f1_s=last["f1_s"], replan_f2_m=last["f2_m"])
        if "cold_wall_time_s" in last:
            out.update(cold_replan_time_s=last["cold_wall_time_s"], cold_replan_generations_n=last["cold_generations"],
                       cold_replan_f1_s=last["cold_f1_s"], cold_replan_f2_m=last["cold_f2_m"],
                       cold_replan_limits_respected=last["cold_limits_respected"])
    return out


def simulate(seed: int = 0, duration: float | None = None, no_compensation: bool = False,
             params: GraspScenarioParams = PARAMS, settings: NSGA2Settings | None = None,
             moving_target: bool = False, cold_replan: bool = True) -> dict:
    """One trial; returns the plan, the executions ('compensated', 'uncompensated') and the metrics.

    Both executions start from the same state and see the same wind and camera noise, so they observe the
    same T_a^b(0); the plan made in the first one is reused by the second. moving_target: the target is
    relocated during the approach and each execution re-plans (see :class:`GraspScenarioParams`);
    cold_replan: the first execution also re-plans from scratch, for comparison (its result is not used).
    """
    P = params
    rig = PitchCameraRig()
    zeta0 = _start_state(P)
    T_world_base0 = _translation(zeta0[:3]) @ grasp_octocopter.T_VEHICLE_BASE
    trial = _draw_trial(seed, P, T_world_base0)
    if moving_target:
        trial = _draw_relocation(seed, trial, P, T_world_base0)
    s = settings or NSGA2Settings()
    wall0 = time.perf_counter()
    cache: dict[str, _Plan] = {}

    def make_plan(plant: GraspPlant, latest) -> _Plan:
        if "plan" not in cache:
            cache["plan"] = _observe_and_plan(trial, plant, latest, zeta0, P, rig, seed, s)
        return cache["plan"]

    modes = ("uncompensated",) if no_compensation else ("compensated", "uncompensated")
    runs = {}
    for mode in modes:
        runs[mode], planned = _execute(trial, zeta0, mode == "compensated", P, rig, duration, make_plan,
                                       replanning=s if moving_target else None, seed=seed,
                                       cold_replan=cold_replan and mode == modes[0])
    metrics: dict = {"mode": "no_compensation" if no_compensation else "compensation", "plan_status": planned.status}
    grasp_plan = planned.grasp_plan
    if grasp_plan is not None:
        v = grasp_plan.verification
        metrics.update(
            plan_time_s=grasp_plan.plan_time_s,
            f1_s=grasp_plan.t_g,
            f2_m=grasp_plan.arc_length_m,
            pareto_size_n=len(grasp_plan.front_F),
            T_a_s=float(grasp_plan.x[0]),
            T_b_s=float(grasp_plan.x[1]),
            min_clearance_m=v.min_clearance_m,
            limits_respected=v.limits_respected,
            velocity_ratio=v.velocity_ratio,
            acceleration_ratio=v.acceleration_ratio,
        )
    main = runs[modes[0]]
    if moving_target:
        metrics["relocation_m"] = float(np.linalg.norm(trial.relocation_world))
        metrics["relocation_start_s"] = trial.relocation_start_s
        metrics.update(_replan_metrics(main))
        followed = [seg.grasp_plan.verification for seg in main.segments]
        if followed:  # every trajectory the arm followed, the first plan's and the re-plans'
            metrics["limits_respected"] = all(v.limits_respected for v in followed)
            metrics["min_clearance_m"] = min(v.min_clearance_m for v in followed)
        if not no_compensation:
            metrics.update(_replan_metrics(runs["uncompensated"], "_no_compensation"))
    metrics["grasp_success"] = main.success
    metrics["grasp_result"] = main.reason
    metrics["grasp_error_m"] = float(np.linalg.norm(main.error_at_close))
    metrics["executed_min_clearance_m"] = float(main.clearance.min()) if len(main.clearance) else float("nan")
    metrics["max_shake_m"] = float(main.shake.max()) if len(main.shake) else 0.0
    if not no_compensation:
        other = runs["uncompensated"]
        metrics["grasp_success_no_compensation"] = other.success
        metrics["grasp_result_no_compensation"] = other.reason
        metrics["grasp_error_no_compensation_m"] = float(np.linalg.norm(other.error_at_close))
        metrics["executed_min_clearance_no_compensation_m"] = (
            float(other.clearance.min()) if len(other.clearance) else float("nan")
        )
        metrics["compensation_ik_failures_n"] = main.compensation_failures
    metrics["wall_time_s"] = time.perf_counter() - wall0
    return {"plan": grasp_plan, "runs": runs, "metrics": metrics, "obstacles_base": planned.obstacles_base,
            "params": P, "relocation_start_s": trial.relocation_start_s}


def _plot(sim: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grasp_plan: GraspPlan | None = sim["plan"]
    fig, axes = plt.subplots(2, 3, figsize=(16, 9.5))
    ax = axes[0, 0]
    obstacles = sim["obstacles_base"]
    if obstacles is not None:
        ax.scatter(obstacles[:, 0], obstacles[:, 1], s=4, c="0.3", label="obstacle points")
    if grasp_plan is not None:
        executed = sim["runs"].get("compensated", sim["runs"]["uncompensated"])
        t_exec = sim["params"].observe_s + sim["params"].planning_budget_s
        segments = executed.segments or [_Segment(t_exec, grasp_plan, np.eye(4), np.eye(4), obstacles)]
        t = np.linspace(t_exec, segments[-1].t_end, 300)  # absolute; the followed reference, re-plans included
        starts = np.array([seg.t_start for seg in segments])
        which = np.searchsorted(starts, t, side="right") - 1
        theta, omega, alpha = (np.column_stack([segments[w].reference(tk)[i] for tk, w in zip(t, which, strict=True)])
                               for i in range(3))
        t = t - t_exec
        chain = grasp_arm.planar_points(theta[:3].T)
        for k in range(0, len(t), 30):
            ax.plot(chain[k, :, 0], chain[k, :, 1], "-", color=plt.cm.viridis(k / len(t)), lw=1.2)
        first = which == 0
        ax.plot(chain[first, -1, 0], chain[first, -1, 1], "r-", lw=2, label="planned end-effector path")
        first_goal = grasp_arm.planar_points(grasp_plan.problem.q_goal)[-1]
        if len(segments) > 1:
            ax.plot(chain[~first, -1, 0], chain[~first, -1, 1], "m-", lw=2, label="re-planned end-effector path")
            lost = grasp_arm.planar_points(segments[0].reference(segments[0].t_end)[0][:3])[-1]
            ax.plot(*lost, "rx", ms=10, label="first goal (target before the move)")
            moved = grasp_arm.planar_points(segments[-1].grasp_plan.problem.q_goal)[-1]
            ax.plot(*moved, "m*", ms=14, label="goal at the moved target")
        else:
            ax.plot(*first_goal, "r*", ms=12, label="goal")
        # the safety distance around the cloud, as seen by the arm's plane (points off the plane count less)
        lo, hi = obstacles[:, :2].min(axis=0) - 0.1, obstacles[:, :2].max(axis=0) + 0.1
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 160), np.linspace(lo[1], hi[1], 160))
        dots = np.stack([gx, gy], axis=-1)[..., None, :].repeat(2, axis=-2)  # zero-length "links"
        field = PlanarLinkClearance.from_points(obstacles).link_clearance(dots)
        d_safe = sim["params"].d_safe_m
        ax.contour(gx, gy, field, levels=[d_safe], colors="0.5", linestyles="--", linewidths=0.8)
        ax.plot([], [], "--", color="0.5", lw=0.8, label=f"d_safe = {d_safe:.2f} m")
        names = ("joint 1", "joint 2", "joint 3", "joint 4")
        moving = executed.t >= t_exec
        for j in range(4):
            line = axes[0, 1].plot(t, theta[j], label=names[j])[0]
            axes[0, 1].plot(executed.t[moving] - t_exec, executed.q[moving, j], "--", color=line.get_color(), lw=0.9)
            axes[0, 2].plot(t, omega[j], label=names[j])
            axes[1, 0].plot(t, alpha[j], label=names[j])
        lim = grasp_plan.problem.limits
        for a, bound, title, unit in ((axes[0, 2], lim.velocity[0], "joint velocity", "rad/s"),
                                      (axes[1, 0], lim.acceleration[0], "joint acceleration", "rad/s^2")):
            a.axhline(bound, color="k", ls=":")
            a.axhline(-bound, color="k", ls=":")
            a.set_title(f"(planned) {title}")
            a.set_ylabel(unit)
        axes[0, 1].set_title("joint angle: planned (solid), servo readings under compensation (dashed)")
        axes[0, 1].set_ylabel("rad")
        for a in (axes[0, 1], axes[0, 2], axes[1, 0]):
            for r in executed.replans:
                a.axvline(r["t_detect_s"] - t_exec, color="m", ls=":", lw=1.0)
                a.axvline(r["t_switch_s"] - t_exec, color="m", ls="-", lw=1.0)
            if executed.replans:
                a.plot([], [], "m:", lw=1.0, label="relocation detected")
                a.plot([], [], "m-", lw=1.0, label="switch to the re-plan")
            a.set_xlabel("t - t_start (s)")
            a.legend(fontsize=7)
            a.grid(alpha=0.3)
        F = grasp_plan.front_F
        axes[1, 1].plot(F[:, 0], F[:, 1], "o", ms=4, label="Pareto front")
        axes[1, 1].plot(F[grasp_plan.chosen, 0], F[grasp_plan.chosen, 1], "r*", ms=14, label="chosen")
        axes[1, 1].set_xlabel("f1 = t_g (s)")
        axes[1, 1].set_ylabel("f2 = end-effector arc length (m)")
        title = f"NSGA-II front, planned in {grasp_plan.plan_time_s:.2f} s"
        for seg in segments[1:]:
            G = seg.grasp_plan
            axes[1, 1].plot(G.front_F[:, 0], G.front_F[:, 1], "s", ms=4, mfc="none", color="m",
                            label=f"re-plan front (warm, {G.generations} generations)")
            axes[1, 1].plot(G.front_F[G.chosen, 0], G.front_F[G.chosen, 1], "m*", ms=14, label="re-plan chosen")
            title += f"; re-planned in {G.plan_time_s:.2f} s"
        axes[1, 1].set_title(title)
        axes[1, 1].legend(fontsize=8)
        axes[1, 1].grid(alpha=0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x0 (m)")
    ax.set_ylabel("y0 (m)")
    ax.set_title("arm plane: planned path and obstacle cloud")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    a = axes[1, 2]
    for mode, run in sim["runs"].items():
        if len(run.t):
            a.plot(run.t, np.linalg.norm(run.grasp_error, axis=1), label=f"grasp error, {mode} ({run.reason})")
            a.plot(run.t, run.shake, ":", label=f"vehicle shake, {mode}")
    for r in executed.replans if grasp_plan is not None else ():
        a.axvline(r["t_switch_s"], color="m", lw=1.0)
    if grasp_plan is not None and executed.replans:
        a.plot([], [], "m-", lw=1.0, label="switch to the re-plan (compensated run)")
    if np.isfinite(sim["relocation_start_s"]):
        a.axvspan(sim["relocation_start_s"], sim["relocation_start_s"] + sim["params"].relocation_duration_s,
                  color="m", alpha=0.15, label="target relocation")
    a.set_xlabel("t (s)")
    a.set_ylabel("m")
    a.set_title("execution under disturbance")
    a.legend(fontsize=7)
    a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@register(
    "grasp",
    "seed 001: NSGA-II two-stage quintic plan around two obstacles, grasp under wind with visual compensation",
    options={"no-compensation": "execute the plan without the visual trajectory compensation (eq 20-22)",
             "moving-target": "relocate the target by 10-18 cm during the approach; detect it and re-plan from a "
                              "warm start (not from seed 001)"},
    success_metric="grasp_success",
)
def run(seed: int = 0, duration: float | None = None, no_compensation: bool = False,
        moving_target: bool = False) -> ScenarioResult:
    """One randomized trial of the grasp (seed selects target pose, obstacles, wind, drift, noise, and the
    relocation with moving_target)."""
    sim = simulate(seed=seed, duration=duration, no_compensation=no_compensation, moving_target=moving_target)
    main = sim["runs"]["uncompensated" if no_compensation else "compensated"]
    series = {"t": main.t, "q": main.q, "grasp_error": main.grasp_error, "shake": main.shake}
    return ScenarioResult("grasp", sim["metrics"], series, plot=lambda path: _plot(sim, path))
