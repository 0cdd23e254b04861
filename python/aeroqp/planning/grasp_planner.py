"""Multi-objective grasp trajectory planning of seed 001 (Sec. 5.2-5.3, eq 13-17), solved with NSGA-II.

The three planar joints of the seed 001 arm follow two-stage quintic curves (eq 10-12) from the measured
start angles (at rest, or moving: a re-plan from the state of the trajectory being executed) to the
inverse-kinematics goal angles (rest). The decision vector is eq 17,
B_p = (T_a, T_b, A_s, Theta_m, Omega_m, A_m, A_e) (17 numbers for m = 3 joints); the objectives are
f1 = t_g and f2 = the end-effector arc length (eq 14-15); the constraints (eq 16) bound the sampled joint
angles, velocities and accelerations, keep every obstacle point more than d_safe from every link segment
and keep each stage in (0, t_max]. The whole population is evaluated at once (numpy and the C++ clearance
kernel) and pymoo's NSGA-II generations run on arrays (:mod:`aeroqp.planning.nsga2`).
"""

from __future__ import annotations

import time
from contextlib import nullcontext
from dataclasses import dataclass, field

import numpy as np

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.force._checks import as_array, as_scalar, as_vector, within
from aeroqp.models import grasp_arm, grasp_octocopter
from aeroqp.planning.clearance import PlanarLinkClearance
from aeroqp.planning.nsga2 import nsga2
from aeroqp.planning.quintic import TwoStageQuintic, evaluate_quintic, quintic_coefficients
from aeroqp.progress import bar

N_PLANNED = 3  # seed 001 Sec. 5.1: the wrist joint only changes the attitude, three joints are planned
N_VAR = 5 * N_PLANNED + 2  # eq 17: k = 5 m + 2


@dataclass(frozen=True)
class PlanningLimits:
    """Bounds of eq 16 for the planned joints (rad, rad/s, rad/s^2, s).

    Defaults: seed 001 Sec. 7.1 (velocity pi/2, acceleration pi, each stage in (0, 5] s) and the joint
    ranges of :mod:`aeroqp.models.grasp_octocopter`. t_min, the shortest stage, is not in seed 001 (it
    writes an open bound 0 < T): 0.05 s, five control periods of the 100 Hz follower.
    """

    lower: np.ndarray = field(default_factory=lambda: grasp_octocopter.JOINT_LOWER[:N_PLANNED].copy())
    upper: np.ndarray = field(default_factory=lambda: grasp_octocopter.JOINT_UPPER[:N_PLANNED].copy())
    velocity: np.ndarray = field(default_factory=lambda: grasp_octocopter.VELOCITY_LIMIT[:N_PLANNED].copy())
    acceleration: np.ndarray = field(
        default_factory=lambda: grasp_octocopter.ACCELERATION_LIMIT[:N_PLANNED].copy()
    )
    t_min: float = 0.05
    t_max: float = 5.0


@dataclass(frozen=True)
class NSGA2Settings:
    """NSGA-II settings. Defaults: seed 001 Sec. 7.1 (population 60, 150 iterations, crossover index 50 and
    rate 1.0, mutation index 20 and rate 0.5; the rate is pymoo's per-individual mutation probability).
    warm_generations: generations of a warm-started re-plan (not in seed 001; chosen for a <= 0.2 s re-plan).
    """

    pop_size: int = 60
    generations: int = 150
    sbx_eta: float = 50.0
    sbx_prob: float = 1.0
    pm_eta: float = 20.0
    pm_prob: float = 0.5
    warm_generations: int = 25


@dataclass(frozen=True)
class Verification:
    """A trajectory checked on a fine time grid (``dt`` s) instead of the planner's samples.

    Ratios are max |value| / limit (<= 1 respects the limit); angle_margin_rad is the smallest distance to
    a joint limit (>= 0 respects it); min_clearance_m is the exact smallest obstacle-to-link distance.
    """

    limits_respected: bool
    angle_margin_rad: float
    velocity_ratio: float
    acceleration_ratio: float
    min_clearance_m: float
    arc_length_m: float


class GraspPlanningProblem:
    """The planning problem of eq 14-17 for the seed 001 arm, vectorised over candidate decision vectors.

    q_start, q_goal: (3,) angles of joints 1-3 at the start (measured) and goal (from IK, at rest).
    omega_start, alpha_start: (3,) joint velocities (rad/s) and accelerations (rad/s^2) at the start; None
    (the default) is seed 001's rest start (Omega_s = 0, Sec. 5.3) with A_s a decision variable (eq 17). A
    re-plan while the arm moves gives both: eq 12 takes any start state, so stage a then starts from the
    measured (theta, omega, alpha) and the three A_s entries of eq 17 are no longer free (the decision vector
    keeps its layout; :meth:`trajectories` uses alpha_start for them and :func:`plan` writes it into the
    returned front). Both must be within the velocity and acceleration limits.
    obstacles_base: (N, 3) obstacle points in the arm base frame (the arm plane is z = 0).
    d_safe: safety distance (m). n_per_stage: samples per stage (the paper's sampling period Delta t, here a
    fixed count per stage so that candidates of different durations share one array). sample_margin: the
    sampled constraints are tightened by this fraction (limits * (1 - margin), d_safe * (1 + 10 margin)) so
    that the optimum, which touches them, also holds between the samples; :meth:`verify` checks the true
    limits on a fine grid. Not in seed 001; 1 % here.
    """

    def __init__(
        self,
        q_start: np.ndarray,
        q_goal: np.ndarray,
        obstacles_base: np.ndarray,
        d_safe: float,
        limits: PlanningLimits | None = None,
        n_per_stage: int = 16,
        sample_margin: float = 0.01,
        cell: float = 0.03,
        omega_start: np.ndarray | None = None,
        alpha_start: np.ndarray | None = None,
    ) -> None:
        self.limits = PlanningLimits() if limits is None else limits
        lim = self.limits
        self.q_start = self._angles("q_start", q_start)
        self.q_goal = self._angles("q_goal", q_goal)
        if (omega_start is None) != (alpha_start is None):
            raise BoundsError("omega_start and alpha_start must be given together (a moving start) or not at all")
        self.moving_start = omega_start is not None
        self.omega_start = np.zeros(N_PLANNED)
        self.alpha_start: np.ndarray | None = None
        if self.moving_start:
            self.omega_start = within("omega_start", as_vector("omega_start", omega_start, N_PLANNED),
                                      -lim.velocity, lim.velocity, "the velocity limits")
            self.alpha_start = within("alpha_start", as_vector("alpha_start", alpha_start, N_PLANNED),
                                      -lim.acceleration, lim.acceleration, "the acceleration limits")
        self.d_safe = as_scalar("d_safe", d_safe, low=0.0, strict_low=True)
        self.n_per_stage = int(as_scalar("n_per_stage", n_per_stage, low=2.0))
        self.sample_margin = as_scalar("sample_margin", sample_margin, low=0.0, high=0.1)
        self.cell = float(cell)
        self._shrink = 1.0 - self.sample_margin
        self._d_plan = self.d_safe * (1.0 + 10.0 * self.sample_margin)
        self.obstacles_base = np.asarray(obstacles_base, dtype=float)
        self.clearance = PlanarLinkClearance.from_points(self.obstacles_base, cap=self._d_plan, cell=cell)
        self.exact_clearance = self.clearance.with_cap(np.inf)
        self.xl = np.concatenate([[lim.t_min, lim.t_min], -lim.acceleration, lim.lower, -lim.velocity,
                                  -lim.acceleration, -lim.acceleration])
        self.xu = np.concatenate([[lim.t_max, lim.t_max], lim.acceleration, lim.upper, lim.velocity,
                                  lim.acceleration, lim.acceleration])

    def _angles(self, name: str, q: np.ndarray) -> np.ndarray:
        return within(name, as_vector(name, q, N_PLANNED), self.limits.lower, self.limits.upper, "the joint limits")

    def replanned(self, q_start: np.ndarray, omega_start: np.ndarray, alpha_start: np.ndarray,
                  q_goal: np.ndarray, obstacles_base: np.ndarray) -> GraspPlanningProblem:
        """The problem of a re-plan from the moving state (q_start, omega_start, alpha_start) (3,) each to
        q_goal (3,) around obstacles_base (N, 3) as now seen, with this problem's limits, sampling, margin,
        cell size and d_safe."""
        return GraspPlanningProblem(q_start, q_goal, obstacles_base, self.d_safe, self.limits, self.n_per_stage,
                                    self.sample_margin, self.cell, omega_start=omega_start, alpha_start=alpha_start)

    def with_goal(self, q_goal: np.ndarray) -> GraspPlanningProblem:
        """The same problem with another goal (a re-plan after the target moved); shares the obstacle cells."""
        other = object.__new__(GraspPlanningProblem)
        other.__dict__.update(self.__dict__)
        other.q_goal = self._angles("q_goal", q_goal)
        return other

    def with_start_acceleration(self, X: np.ndarray) -> np.ndarray:
        """X (P, 17) with its A_s entries replaced by alpha_start for a moving start (a copy), else X itself."""
        if not self.moving_start:
            return X
        X = np.array(X, dtype=float)
        X[:, 2:5] = self.alpha_start
        return X

    def trajectories(self, X: np.ndarray) -> TwoStageQuintic:
        """Two-stage quintics of candidates X (P, 17) laid out as eq 17 (A_e is the goal acceleration A_g).

        The start is (q_start, omega_start, A_s): A_s from X at a rest start, alpha_start at a moving start."""
        X = as_array("X", X, (N_VAR,))
        if X.ndim != 2:
            raise ShapeError(f"X must have shape (P, {N_VAR}), got {X.shape}")
        X = self.with_start_acceleration(X)
        T_a, T_b = X[:, 0], X[:, 1]
        A_s, Th_m, Om_m, A_m, A_e = (X[:, 2 + 3 * k : 5 + 3 * k] for k in range(5))
        zero = np.zeros(N_PLANNED)  # seed 001 Sec. 5.3: Omega_g = 0 (and Omega_s = 0 at a rest start)
        return TwoStageQuintic.from_boundary(
            T_a, T_b, (self.q_start, self.omega_start, A_s), (Th_m, Om_m, A_m), (self.q_goal, zero, A_e)
        )

    def _limit_violations(self, theta, omega, alpha, shrink: float = 1.0) -> np.ndarray:
        """Normalised violations (P, 3) of angle, velocity and acceleration limits; <= 0 means respected.

        shrink scales the velocity and acceleration limits (1 for the true limits)."""
        lim = self.limits
        span = (lim.upper - lim.lower)[:, None]
        g_theta = np.maximum(theta - lim.upper[:, None], lim.lower[:, None] - theta) / span
        g_omega = np.abs(omega) / (shrink * lim.velocity[:, None]) - 1.0
        g_alpha = np.abs(alpha) / (shrink * lim.acceleration[:, None]) - 1.0
        return np.stack([g.max(axis=(-2, -1)) for g in (g_theta, g_omega, g_alpha)], axis=-1)

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Objectives F (P, 2) = (t_g s, L_arc m) (eq 14-15) and constraints G (P, 4) <= 0 (eq 16).

        G columns: joint angle, velocity, acceleration violations (normalised) and the clearance deficit
        relative to the (margin-widened) safety distance. At a moving start the first sample, the given start
        state (checked by the plan it comes from, within the true limits but possibly inside the margin), is
        left out of the constraints: no candidate could change it.
        """
        traj = self.trajectories(X)
        _, theta, omega, alpha = traj.sample(self.n_per_stage)  # (P, 3, S)
        chain = grasp_arm.planar_points(np.swapaxes(theta, -1, -2))  # (P, S, 5, 2)
        ee = chain[..., -1, :]
        arc = np.sqrt(np.sum(np.diff(ee, axis=-2) ** 2, axis=-1)).sum(axis=-1)  # eq 15
        first = 1 if self.moving_start else 0
        clearance = self.clearance.link_clearance(chain[:, first:]).min(axis=-1)
        G = np.empty((theta.shape[0], 4))
        G[:, :3] = self._limit_violations(theta[..., first:], omega[..., first:], alpha[..., first:], self._shrink)
        G[:, 3] = (self._d_plan - clearance) / self._d_plan
        F = np.stack([traj.t_g, arc], axis=-1)  # eq 14
        return F, G

    def verify(self, x: np.ndarray, dt: float = 1e-3) -> Verification:
        """Check one decision vector (17,) on a time grid of step dt (s), with exact obstacle distances."""
        traj = self.trajectories(np.asarray(x, dtype=float)[None, :])
        t = np.arange(0.0, float(traj.t_g[0]) + dt, dt)
        theta, omega, alpha = traj.evaluate(np.minimum(t, traj.t_g[0])[None, :])
        g = self._limit_violations(theta, omega, alpha)[0]
        lim = self.limits
        margin = float(np.min(np.minimum(theta[0] - lim.lower[:, None], lim.upper[:, None] - theta[0])))
        chain = grasp_arm.planar_points(theta[0].T)
        clearance = float(self.exact_clearance.link_clearance(chain).min())
        arc = float(np.sqrt(np.sum(np.diff(chain[:, -1, :], axis=0) ** 2, axis=-1)).sum())
        respected = bool(g[0] <= 0.0 and g[1] <= 1e-9 and g[2] <= 1e-9 and clearance > self.d_safe)
        return Verification(respected, margin, float(g[1] + 1.0), float(g[2] + 1.0), clearance, arc)


@dataclass
class GraspPlan:
    """Result of :func:`plan`: the Pareto front, the chosen trajectory and what is needed to re-plan.

    front_X (K, 17), front_F (K, 2) (t_g s, arc m) sorted by t_g; chosen: index into the front (the first
    member, i.e. the fastest, whose fine-grid check passes; seed 001 Sec. 5.3 takes "the first optimization
    solution"); population_X: the final population (warm start of the next re-plan); plan_time_s: wall time of
    :func:`plan` (initial population, NSGA-II, choice with its fine-grid check); q4_start, q4_goal: the wrist
    joint, moved by one quintic over t_g from (q4_start, q4_start_rate, q4_start_accel) to q4_goal at rest
    (a rest start unless re-planned from a moving state); warm: whether it was warm-started.
    """

    problem: GraspPlanningProblem
    front_X: np.ndarray
    front_F: np.ndarray
    chosen: int
    verification: Verification
    population_X: np.ndarray
    plan_time_s: float
    generations: int
    q4_start: float = 0.0
    q4_goal: float = 0.0
    q4_start_rate: float = 0.0
    q4_start_accel: float = 0.0
    warm: bool = False

    @property
    def x(self) -> np.ndarray:
        """The chosen decision vector (17,)."""
        return self.front_X[self.chosen]

    @property
    def t_g(self) -> float:
        """f1 of the chosen solution (s)."""
        return float(self.front_F[self.chosen, 0])

    @property
    def arc_length_m(self) -> float:
        """f2 of the chosen solution (m)."""
        return float(self.front_F[self.chosen, 1])

    def joint_trajectory(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Angles, velocities, accelerations of all four joints at times t (S,) s: three (4, S) arrays."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        traj = self.problem.trajectories(self.x[None, :])
        theta, omega, alpha = (v[0] for v in traj.evaluate(t[None, :]))
        c4 = quintic_coefficients(self.q4_start, self.q4_start_rate, self.q4_start_accel, self.q4_goal, 0.0, 0.0,
                                  self.t_g)  # seed 001 eq 12
        w = evaluate_quintic(c4, np.clip(t, 0.0, self.t_g))
        return tuple(np.vstack([a, b[None, :]]) for a, b in zip((theta, omega, alpha), w, strict=True))


def _choose(problem: GraspPlanningProblem, X: np.ndarray) -> tuple[int, Verification]:
    """The first front member of X (sorted by t_g) that passes the fine-grid check, else the first one."""
    checks = []
    for k in range(len(X)):
        v = problem.verify(X[k])
        if v.limits_respected:
            return k, v
        checks.append(v)
    return 0, checks[0]


def _direct_candidates(problem: GraspPlanningProblem, n: int, rng: np.random.Generator) -> np.ndarray:
    """n decision vectors (n, 17) splitting the single quintic from the start state to the goal at rest.

    Its duration T is 1-1.6 times the shortest rest-to-rest one within the velocity and acceleration limits
    (peaks 1.875 |dq| / T and 5.77 |dq| / T^2); it is split at a random fraction lam of T, where the middle
    state (Theta_m, Omega_m, A_m) is read off it (eq 10-12; at a rest start Omega_m = 30 lam^2 (1 - lam)^2 dq / T),
    and the middle angles are perturbed by 0.3 rad so that some candidates clear the obstacles. A_s is the
    start acceleration (0 at a rest start), A_e = 0.
    """
    lim = problem.limits
    dq = problem.q_goal - problem.q_start
    T_fast = max(np.max(1.875 * np.abs(dq) / lim.velocity), np.sqrt(np.max(5.77 * np.abs(dq) / lim.acceleration)))
    T = T_fast * rng.uniform(1.0, 1.6, n)
    lam = rng.uniform(0.35, 0.65, n)
    alpha_start = np.zeros(N_PLANNED) if problem.alpha_start is None else problem.alpha_start
    c = quintic_coefficients(problem.q_start, problem.omega_start, alpha_start, problem.q_goal, 0.0, 0.0,
                             T[:, None])  # (n, 3, 6), seed 001 eq 12
    theta_m, omega_m, alpha_m = evaluate_quintic(c, (lam * T)[:, None])
    X = np.empty((n, N_VAR))
    X[:, 0], X[:, 1] = lam * T, (1.0 - lam) * T
    X[:, 2:5] = alpha_start
    X[:, 5:8] = theta_m + rng.normal(0.0, 0.3, (n, N_PLANNED))
    X[:, 8:11] = omega_m
    X[:, 11:14] = alpha_m
    X[:, 14:17] = 0.0
    return X


def initial_population(problem: GraspPlanningProblem, size: int, seed: int = 0) -> np.ndarray:
    """A first population (size, 17): half uniform in the bounds, half near the direct motion (clipped).

    Not in seed 001 (which does not say how NSGA-II starts); the direct candidates are
    :func:`_direct_candidates`.
    """
    rng = np.random.default_rng(seed)
    X = rng.uniform(problem.xl, problem.xu, (size, N_VAR))
    X[: size // 2] = _direct_candidates(problem, size // 2, rng)
    return np.clip(X, problem.xl, problem.xu)


def warm_population(problem: GraspPlanningProblem, previous: GraspPlan, size: int, seed: int = 0) -> np.ndarray:
    """The initial population (size, 17) of a warm re-plan: the best half of the previous final population
    (its survivors come in rank order; they carry the way around the obstacles) and, for the rest, direct
    candidates from this problem's start state to its goal (:func:`_direct_candidates`), all clipped to the
    bounds. Not in seed 001 (which says nothing about re-planning); the direct half lets a few generations
    reach a goal that moved by more than a few centimetres and start from a moving state.
    """
    rng = np.random.default_rng(seed)
    n_keep = size - size // 2
    kept = previous.population_X[:n_keep]
    X = np.vstack([kept, _direct_candidates(problem, size - len(kept), rng)])
    return np.clip(X, problem.xl, problem.xu)


def plan(
    problem: GraspPlanningProblem,
    settings: NSGA2Settings | None = None,
    seed: int = 0,
    warm_start: GraspPlan | None = None,
    progress: bool = True,
    q4_start: float = 0.0,
    q4_goal: float = 0.0,
    q4_start_rate: float = 0.0,
    q4_start_accel: float = 0.0,
) -> GraspPlan:
    """Solve eq 16 with pymoo's NSGA-II (seed 001 Sec. 5.3) and return the front and the chosen trajectory.

    The NSGA-II generations are pymoo's, run on arrays by :func:`aeroqp.planning.nsga2.nsga2` (the same
    population as ``pymoo.algorithms.moo.nsga2.NSGA2`` for the same seed, without pymoo's per-individual
    bookkeeping), each generation's population evaluated at once by :meth:`GraspPlanningProblem.evaluate`.
    warm_start: a previous plan (re-planning after the target moved): the initial population is
    :func:`warm_population` (the best half of its final population, which already holds trajectories around
    the obstacles, and direct candidates to the new goal), and this run has ``settings.warm_generations``
    generations instead of ``settings.generations``. progress: count the generations on a progress
    bar (shown only when stderr is a terminal). q4_start, q4_goal: wrist angles (rad); q4_start_rate (rad/s),
    q4_start_accel (rad/s^2): the wrist's start state when re-planning from a moving arm. A problem with a
    moving start (:meth:`GraspPlanningProblem.replanned`) gets alpha_start in the A_s entries of every
    candidate, the warm start's included, and of the returned front and population.
    """
    s = NSGA2Settings() if settings is None else settings
    if s.pop_size < 4 or s.generations < 1 or s.warm_generations < 1:
        raise BoundsError(f"NSGA2Settings out of range: {s}")
    t0 = time.perf_counter()
    if warm_start is None:
        sampling, generations = initial_population(problem, s.pop_size, seed), s.generations
    else:
        sampling, generations = warm_population(problem, warm_start, s.pop_size, seed), s.warm_generations
    sampling = problem.with_start_acceleration(sampling)
    with bar(generations, "NSGA-II", unit="gen") if progress else nullcontext() as shown:
        result = nsga2(problem.evaluate, problem.xl, problem.xu, sampling, generations, sbx_eta=s.sbx_eta,
                       sbx_prob=s.sbx_prob, pm_eta=s.pm_eta, pm_prob=s.pm_prob, seed=seed,
                       callback=(lambda generation: shown.update()) if progress else None)
    pop_X = problem.with_start_acceleration(result.X)
    opt = result.optimum  # the first front, or the least violating candidate (verification will say so)
    opt_X, opt_F = pop_X[opt], result.F[opt]
    order = np.lexsort((opt_F[:, 1], opt_F[:, 0]))
    front_X, front_F = opt_X[order], opt_F[order]
    chosen, verification = _choose(problem, front_X)
    elapsed = time.perf_counter() - t0
    return GraspPlan(
        problem=problem,
        front_X=front_X,
        front_F=front_F,
        chosen=chosen,
        verification=verification,
        population_X=pop_X,
        plan_time_s=elapsed,
        generations=generations,
        q4_start=float(q4_start),
        q4_goal=float(q4_goal),
        q4_start_rate=float(q4_start_rate),
        q4_start_accel=float(q4_start_accel),
        warm=warm_start is not None,
    )
