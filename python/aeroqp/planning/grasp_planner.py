"""Multi-objective grasp trajectory planning of seed 001 (Sec. 5.2-5.3, eq 13-17), solved with NSGA-II.

The three planar joints of the seed 001 arm follow two-stage quintic curves (eq 10-12) from the measured
start angles (rest) to the inverse-kinematics goal angles (rest). The decision vector is eq 17,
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

    q_start, q_goal: (3,) angles of joints 1-3 at the start (measured, at rest) and goal (from IK, at rest).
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
    ) -> None:
        self.limits = PlanningLimits() if limits is None else limits
        self.q_start = self._angles("q_start", q_start)
        self.q_goal = self._angles("q_goal", q_goal)
        self.d_safe = as_scalar("d_safe", d_safe, low=0.0, strict_low=True)
        self.n_per_stage = int(as_scalar("n_per_stage", n_per_stage, low=2.0))
        sample_margin = as_scalar("sample_margin", sample_margin, low=0.0, high=0.1)
        self._shrink = 1.0 - sample_margin
        self._d_plan = self.d_safe * (1.0 + 10.0 * sample_margin)
        self.obstacles_base = np.asarray(obstacles_base, dtype=float)
        self.clearance = PlanarLinkClearance.from_points(self.obstacles_base, cap=self._d_plan, cell=cell)
        self.exact_clearance = self.clearance.with_cap(np.inf)
        lim = self.limits
        self.xl = np.concatenate([[lim.t_min, lim.t_min], -lim.acceleration, lim.lower, -lim.velocity,
                                  -lim.acceleration, -lim.acceleration])
        self.xu = np.concatenate([[lim.t_max, lim.t_max], lim.acceleration, lim.upper, lim.velocity,
                                  lim.acceleration, lim.acceleration])

    def _angles(self, name: str, q: np.ndarray) -> np.ndarray:
        return within(name, as_vector(name, q, N_PLANNED), self.limits.lower, self.limits.upper, "the joint limits")

    def with_goal(self, q_goal: np.ndarray) -> GraspPlanningProblem:
        """The same problem with another goal (a re-plan after the target moved); shares the obstacle cells."""
        other = object.__new__(GraspPlanningProblem)
        other.__dict__.update(self.__dict__)
        other.q_goal = self._angles("q_goal", q_goal)
        return other

    def trajectories(self, X: np.ndarray) -> TwoStageQuintic:
        """Two-stage quintics of candidates X (P, 17) laid out as eq 17 (A_e is the goal acceleration A_g)."""
        X = as_array("X", X, (N_VAR,))
        if X.ndim != 2:
            raise ShapeError(f"X must have shape (P, {N_VAR}), got {X.shape}")
        T_a, T_b = X[:, 0], X[:, 1]
        A_s, Th_m, Om_m, A_m, A_e = (X[:, 2 + 3 * k : 5 + 3 * k] for k in range(5))
        zero = np.zeros(N_PLANNED)  # seed 001 Sec. 5.3: Omega_s = Omega_g = 0
        return TwoStageQuintic.from_boundary(
            T_a, T_b, (self.q_start, zero, A_s), (Th_m, Om_m, A_m), (self.q_goal, zero, A_e)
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
        relative to the (margin-widened) safety distance.
        """
        traj = self.trajectories(X)
        _, theta, omega, alpha = traj.sample(self.n_per_stage)  # (P, 3, S)
        chain = grasp_arm.planar_points(np.swapaxes(theta, -1, -2))  # (P, S, 5, 2)
        ee = chain[..., -1, :]
        arc = np.sqrt(np.sum(np.diff(ee, axis=-2) ** 2, axis=-1)).sum(axis=-1)  # eq 15
        clearance = self.clearance.link_clearance(chain).min(axis=-1)
        G = np.empty((theta.shape[0], 4))
        G[:, :3] = self._limit_violations(theta, omega, alpha, self._shrink)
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
    joint, moved by one rest-to-rest quintic over t_g.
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
        c4 = quintic_coefficients(self.q4_start, 0.0, 0.0, self.q4_goal, 0.0, 0.0, self.t_g)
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


def initial_population(problem: GraspPlanningProblem, size: int, seed: int = 0) -> np.ndarray:
    """A first population (size, 17): half uniform in the bounds, half near the direct rest-to-rest motion.

    Not in seed 001 (which does not say how NSGA-II starts). The direct candidates split the single quintic
    from start to goal, slow enough for the velocity and acceleration limits (rest-to-rest peaks
    1.875 |dq| / T and 5.77 |dq| / T^2) and 1-1.6 times slower, at a random fraction of its duration, and
    perturb the middle angles by 0.3 rad so that some of them clear the obstacles.
    """
    rng = np.random.default_rng(seed)
    lim = problem.limits
    X = rng.uniform(problem.xl, problem.xu, (size, N_VAR))
    n = size // 2
    dq = problem.q_goal - problem.q_start
    T_fast = max(np.max(1.875 * np.abs(dq) / lim.velocity), np.sqrt(np.max(5.77 * np.abs(dq) / lim.acceleration)))
    T = T_fast * rng.uniform(1.0, 1.6, n)
    lam = rng.uniform(0.35, 0.65, n)
    shape = 10 * lam**3 - 15 * lam**4 + 6 * lam**5
    X[:n, 0], X[:n, 1] = lam * T, (1.0 - lam) * T
    X[:n, 2:5] = 0.0
    X[:n, 5:8] = problem.q_start + shape[:, None] * dq + rng.normal(0.0, 0.3, (n, N_PLANNED))
    X[:n, 8:11] = (30 * lam**2 * (1 - lam) ** 2 / T)[:, None] * dq
    X[:n, 11:14] = (60 * lam * (1 - lam) * (1 - 2 * lam) / T**2)[:, None] * dq
    X[:n, 14:17] = 0.0
    return np.clip(X, problem.xl, problem.xu)


def plan(
    problem: GraspPlanningProblem,
    settings: NSGA2Settings | None = None,
    seed: int = 0,
    warm_start: GraspPlan | None = None,
    progress: bool = True,
    q4_start: float = 0.0,
    q4_goal: float = 0.0,
) -> GraspPlan:
    """Solve eq 16 with pymoo's NSGA-II (seed 001 Sec. 5.3) and return the front and the chosen trajectory.

    The NSGA-II generations are pymoo's, run on arrays by :func:`aeroqp.planning.nsga2.nsga2` (the same
    population as ``pymoo.algorithms.moo.nsga2.NSGA2`` for the same seed, without pymoo's per-individual
    bookkeeping), each generation's population evaluated at once by :meth:`GraspPlanningProblem.evaluate`.
    warm_start: a previous plan (re-planning after the target moved): its final population, clipped to the
    bounds, is this run's initial population, and this run has ``settings.warm_generations`` generations
    instead of ``settings.generations``; the previous population already holds trajectories around the
    obstacles, so a few generations move it to the new goal. progress: count the generations on a progress
    bar (shown only when stderr is a terminal). q4_start, q4_goal: wrist angles (rad).
    """
    s = NSGA2Settings() if settings is None else settings
    if s.pop_size < 4 or s.generations < 1 or s.warm_generations < 1:
        raise BoundsError(f"NSGA2Settings out of range: {s}")
    t0 = time.perf_counter()
    if warm_start is None:
        sampling, generations = initial_population(problem, s.pop_size, seed), s.generations
    else:
        sampling = np.clip(warm_start.population_X, problem.xl, problem.xu)
        generations = s.warm_generations
    with bar(generations, "NSGA-II", unit="gen") if progress else nullcontext() as shown:
        result = nsga2(problem.evaluate, problem.xl, problem.xu, sampling, generations, sbx_eta=s.sbx_eta,
                       sbx_prob=s.sbx_prob, pm_eta=s.pm_eta, pm_prob=s.pm_prob, seed=seed,
                       callback=(lambda generation: shown.update()) if progress else None)
    pop_X = result.X
    opt = result.optimum  # the first front, or the least violating candidate (verification will say so)
    opt_X, opt_F = result.X[opt], result.F[opt]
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
    )
