"""The behavior supervisor of seed 000 (sections V-C and VII-A): a finite-state automaton over compound behaviors.

Each state of the automaton is one allowed compound behavior, either *functional* (FB+MJL: the mission) or
*safety* (a safety elementary behavior raised in priority). The inputs are the rules R1-R4 of section VII-A:

- R1: sigma_MJL > 0 for all t in [t*, t* + dt]  (MJL at second priority cannot clear the joint limits),
- R2: sigma_MJL = 0 for all t in [t*, t* + dt]  (limits cleared and kept clear: drop MJL back),
- R3: ||p_V1 - p_V2|| < d_IV  AND  (V1 moves toward V2  OR  V2 moves toward V1)   (raise IV),
- R4: ||p_V1 - p_V2|| >= d_IV AND  V1 not toward V2  AND  V2 not toward V1        (drop IV),

so R1/R2 carry the dwell time dt and R3/R4 a hysteresis band (neither holds close-and-separating or
far-and-approaching: the state is kept). :func:`check_automaton` proves, by enumerating every state and
every combination of the raw conditions the rules are built from, that the transition table is consistent
(exactly one next state), complete (some next state) and that it implements R1-R4.
"""

from __future__ import annotations

import enum
import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroqp.behaviors.compound import CompoundBehavior
from aeroqp.errors import BoundsError, ModelError, NonFiniteError, ShapeError, UnknownNameError
from aeroqp.force._checks import as_scalar, as_vector


@dataclass(frozen=True)
class Rules:
    """The inputs of the automaton: the rules R1-R4 of seed 000 section VII-A, evaluated now."""

    r1: bool
    r2: bool
    r3: bool
    r4: bool


@dataclass(frozen=True)
class Atoms:
    """The raw conditions the rules are built from, one tuple entry per neighbouring vehicle.

    mjl_positive: sigma_MJL > 0 now.
    mjl_settled: the current sign of sigma_MJL (positive or zero) has held for at least the dwell time.
    near[j]: ||p_self - p_j|| < d_IV.
    self_approaching[j]: p_self_dot . (p_j - p_self) > 0.
    other_approaching[j]: p_j_dot . (p_self - p_j) > 0.
    """

    mjl_positive: bool
    mjl_settled: bool
    near: tuple[bool, ...]
    self_approaching: tuple[bool, ...]
    other_approaching: tuple[bool, ...]


def rules_from_atoms(atoms: Atoms) -> Rules:
    """Rules R1-R4 of seed 000 section VII-A from the raw conditions, for any number of neighbours.

    With several neighbours, IV is raised when the rule R3 holds for some neighbour and dropped when R4
    holds for all of them (with one neighbour this is exactly the paper's pair of rules).
    """
    r1 = atoms.mjl_positive and atoms.mjl_settled
    r2 = (not atoms.mjl_positive) and atoms.mjl_settled
    pairs = list(zip(atoms.near, atoms.self_approaching, atoms.other_approaching, strict=True))
    r3 = any(near and (toward or other_toward) for near, toward, other_toward in pairs)
    r4 = all((not near) and (not toward) and (not other_toward) for near, toward, other_toward in pairs)
    return Rules(r1=r1, r2=r2, r3=r3, r4=r4)


class StateKind(enum.Enum):
    """Functional states carry the mission; safety states raise a safety behavior in priority."""

    FUNCTIONAL = "functional"
    SAFETY = "safety"


@dataclass(frozen=True)
class SupervisorState:
    """One state of the automaton: a compound behavior and the safety modes it stands for.

    modes: the safety modes raised in this state (``"IV"``: inter-vehicle distance at the top,
    ``"MJL"``: joint limits above the functional behavior); empty for the functional state.
    """

    behavior: CompoundBehavior
    modes: frozenset[str]

    @property
    def name(self) -> str:
        """The compound behavior's name (its levels' task names joined by '+')."""
        return self.behavior.name

    @property
    def kind(self) -> StateKind:
        """SAFETY when any safety mode is active, else FUNCTIONAL."""
        return StateKind.SAFETY if self.modes else StateKind.FUNCTIONAL


@dataclass(frozen=True)
class Transition:
    """A guarded edge ``source -> target``; ``label`` prints the guard (self-loops are explicit edges too)."""

    source: str
    target: str
    guard: Callable[[Rules], bool]
    label: str


MODE_RULES: dict[str, tuple[str, str]] = {"IV": ("r3", "r4"), "MJL": ("r1", "r2")}
"""Safety mode -> (rule that raises it, rule that drops it), seed 000 section VII-A."""


class Automaton:
    """States, initial state and guarded transitions of a supervisor.

    The transition table must give exactly one next state for every state and rule combination; the
    constructor does not check that (see :func:`check_automaton`), :class:`Supervisor` does.
    """

    def __init__(self, states: Sequence[SupervisorState], initial: str, transitions: Sequence[Transition]):
        self.states: dict[str, SupervisorState] = {}
        for state in states:
            if state.name in self.states:
                raise ModelError(f"states: {state.name!r} appears twice")
            unknown = set(state.modes) - set(MODE_RULES)
            if unknown:
                raise UnknownNameError(f"state {state.name!r}: unknown modes {sorted(unknown)}; "
                                       f"known modes: {sorted(MODE_RULES)}")
            self.states[state.name] = state
        if not self.states:
            raise ModelError("states: the automaton needs at least one state")
        self._require(initial, "initial")
        for k, tr in enumerate(transitions):
            self._require(tr.source, f"transitions[{k}].source")
            self._require(tr.target, f"transitions[{k}].target")
        self.initial = initial
        self.transitions: tuple[Transition, ...] = tuple(transitions)
        self._outgoing: dict[str, tuple[Transition, ...]] = {
            name: tuple(tr for tr in self.transitions if tr.source == name) for name in self.states
        }

    def _require(self, name: str, what: str) -> None:
        if name not in self.states:
            raise UnknownNameError(f"{what}: unknown state {name!r}; states: {', '.join(self.states)}")

    def outgoing(self, state: str) -> tuple[Transition, ...]:
        """The transitions leaving ``state`` (including its explicit self-loop edges)."""
        self._require(state, "state")
        return self._outgoing[state]

    def fired(self, state: str, rules: Rules) -> list[Transition]:
        """Every outgoing transition of ``state`` whose guard holds under ``rules``."""
        return [tr for tr in self.outgoing(state) if tr.guard(rules)]

    def next_state(self, state: str, rules: Rules) -> str:
        """The unique next state; raises ModelError if the table is inconsistent or incomplete here."""
        fired = self.fired(state, rules)
        if len(fired) != 1:
            raise ModelError(f"state {state!r} under {rules}: {len(fired)} transitions fire "
                             f"({[tr.label for tr in fired]}); the automaton must give exactly one")
        return fired[0].target


def paper_automaton(functional: CompoundBehavior, *, inter_vehicle: bool) -> Automaton:
    """The supervisor of seed 000 Fig. 8 for one UAVM, FB being ``functional``'s first behavior.

    functional: the functional compound behavior FB+MJL (EEC+MJL for UAVM1, FoV+MJL for UAVM2).
    inter_vehicle: whether the IV safety states exist (the paper defines R3/R4 for every UAVM).

    States: FB+MJL (initial), MJL+FB (R1 / R2), and with IV: IV+FB+MJL (R3 / R4) and IV+MJL+FB, the state
    in which both safety modes hold at once; the paper's figure is not recoverable from its text, so the
    last one is added to keep the automaton complete when R1 and R3 hold together (IV stays on top, as
    "safety behaviors, as obstacles avoidance, have always highest priority", section V-B).
    """
    if len(functional.levels) < 2 or functional.levels[-1] != ("MJL",):
        raise ModelError(f"functional: expected an FB+MJL compound behavior, got {functional.name!r}")
    fb_levels = functional.levels[:-1]
    mjl = (("MJL",),)
    iv = (("IV",),)

    def state(levels: tuple[tuple[str, ...], ...], modes: set[str]) -> SupervisorState:
        name = "+".join("+".join(level) for level in levels)
        return SupervisorState(CompoundBehavior(name, levels), frozenset(modes))

    s_fun = state(fb_levels + mjl, set())
    s_mjl = state(mjl + fb_levels, {"MJL"})
    states = [s_fun, s_mjl]
    n_fun, n_mjl = s_fun.name, s_mjl.name
    if not inter_vehicle:
        transitions = [*_edges(n_fun, ("r1",), {(False,): n_fun, (True,): n_mjl}),
                       *_edges(n_mjl, ("r2",), {(False,): n_mjl, (True,): n_fun})]
        return Automaton(states, n_fun, transitions)
    s_iv = state(iv + fb_levels + mjl, {"IV"})
    s_both = state(iv + mjl + fb_levels, {"IV", "MJL"})
    states += [s_iv, s_both]
    n_iv, n_both = s_iv.name, s_both.name
    F, T = False, True
    # seed 000 Fig. 8 with R1-R4: (raise/drop IV rule, raise/drop MJL rule) -> next state, for every source
    transitions = [
        *_edges(n_fun, ("r3", "r1"), {(F, F): n_fun, (F, T): n_mjl, (T, F): n_iv, (T, T): n_both}),
        *_edges(n_mjl, ("r3", "r2"), {(F, F): n_mjl, (F, T): n_fun, (T, F): n_both, (T, T): n_iv}),
        *_edges(n_iv, ("r4", "r1"), {(F, F): n_iv, (F, T): n_both, (T, F): n_fun, (T, T): n_mjl}),
        *_edges(n_both, ("r4", "r2"), {(F, F): n_both, (F, T): n_iv, (T, F): n_mjl, (T, T): n_fun}),
    ]
    return Automaton(states, n_fun, transitions)


def _edges(source: str, rules: tuple[str, ...], targets: dict[tuple[bool, ...], str]) -> list[Transition]:
    """One explicit edge per combination of ``rules`` (names of :class:`Rules` fields) leaving ``source``."""

    def guard(values: tuple[bool, ...]) -> Callable[[Rules], bool]:
        return lambda r: tuple(getattr(r, name) for name in rules) == values

    return [Transition(source, target, guard(values),
                       " and ".join(name.upper() if v else f"not {name.upper()}" for name, v in zip(rules, values,
                                                                                                  strict=True)))
            for values, target in targets.items()]


@dataclass
class CheckReport:
    """Outcome of :func:`check_automaton`.

    overlaps: (state, atoms, targets) where more than one transition fires (inconsistency).
    gaps: (state, atoms) where no transition fires (incompleteness).
    rule_violations: (state, atoms, target, expected) where the target contradicts R1-R4.
    unreachable: states no input sequence reaches from the initial state.
    dead_transitions: labels of transitions no state/input combination fires.
    """

    n_cases: int
    overlaps: list[tuple[str, Atoms, tuple[str, ...]]] = field(default_factory=list)
    gaps: list[tuple[str, Atoms]] = field(default_factory=list)
    rule_violations: list[tuple[str, Atoms, str, str | None]] = field(default_factory=list)
    unreachable: list[str] = field(default_factory=list)
    dead_transitions: list[str] = field(default_factory=list)

    @property
    def consistent(self) -> bool:
        """At most one next state for every state and input combination."""
        return not self.overlaps

    @property
    def complete(self) -> bool:
        """At least one next state everywhere, every state reachable, no transition that can never fire."""
        return not self.gaps and not self.unreachable and not self.dead_transitions

    @property
    def ok(self) -> bool:
        """True when the automaton is consistent and complete and breaks no rule."""
        return self.consistent and self.complete and not self.rule_violations


def enumerate_atoms(n_neighbors: int) -> list[Atoms]:
    """Every combination of the raw conditions for ``n_neighbors`` neighbouring vehicles (2^(2+3n))."""
    if n_neighbors < 1:
        raise BoundsError(f"n_neighbors must be >= 1, got {n_neighbors}")
    out = []
    for bits in itertools.product((False, True), repeat=2 + 3 * n_neighbors):
        rest = bits[2:]
        out.append(Atoms(bits[0], bits[1], tuple(rest[0::3]), tuple(rest[1::3]), tuple(rest[2::3])))
    return out


def _expected_modes(modes: frozenset[str], rules: Rules, available: set[str]) -> frozenset[str]:
    """The safety modes R1-R4 prescribe after ``rules`` (seed 000 section VII-A), among ``available``."""
    out = set()
    for mode in available:
        raise_rule, drop_rule = MODE_RULES[mode]
        if mode in modes:
            keep = not getattr(rules, drop_rule)
        else:
            keep = getattr(rules, raise_rule)
        if keep:
            out.add(mode)
    return frozenset(out)


def check_automaton(automaton: Automaton, n_neighbors: int = 1) -> CheckReport:
    """Prove consistency, completeness and rule conformance of ``automaton`` by enumeration.

    For every state and every combination of raw conditions (:func:`enumerate_atoms`), the rules are
    evaluated with :func:`rules_from_atoms` and the outgoing guards counted: exactly one must fire, and its
    target must carry the safety modes R1-R4 prescribe. Reachability from the initial state and transitions
    that never fire are reported too.
    """
    cases = enumerate_atoms(n_neighbors)
    report = CheckReport(n_cases=len(cases) * len(automaton.states))
    available = set().union(*(s.modes for s in automaton.states.values()))
    by_modes = {s.modes: s.name for s in automaton.states.values()}
    used: set[int] = set()
    successors: dict[str, set[str]] = {name: set() for name in automaton.states}
    for name, state in automaton.states.items():
        for atoms in cases:
            rules = rules_from_atoms(atoms)
            fired = automaton.fired(name, rules)
            used.update(id(tr) for tr in fired)
            successors[name].update(tr.target for tr in fired)
            if not fired:
                report.gaps.append((name, atoms))
                continue
            if len(fired) > 1:
                report.overlaps.append((name, atoms, tuple(tr.target for tr in fired)))
            expected = by_modes.get(_expected_modes(state.modes, rules, available))
            for tr in fired:
                if tr.target != expected:
                    report.rule_violations.append((name, atoms, tr.target, expected))
    reached, frontier = {automaton.initial}, [automaton.initial]
    while frontier:
        for nxt in successors[frontier.pop()]:
            if nxt not in reached:
                reached.add(nxt)
                frontier.append(nxt)
    report.unreachable = [name for name in automaton.states if name not in reached]
    report.dead_transitions = [f"{tr.source} -> {tr.target} [{tr.label}]"
                               for tr in automaton.transitions if id(tr) not in used]
    return report


def _rows3(value: np.ndarray, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1 and arr.shape == (3,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
        raise ShapeError(f"{what}: expected shape (k, 3) with k >= 1, got {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{what}: holds NaN or Inf")
    return arr


_TIME_EPS_S = 1e-9
"""Slack on the dwell-time comparison, so that sampled times such as k * 0.02 s meet it exactly."""


class RuleMonitor:
    """Evaluates the raw conditions of R1-R4 from measured signals, keeping the dwell-time timer.

    d_iv_m: safety distance d_IV [m] (6 m in seed 000 section VII).
    dwell_s: the interval dt of R1/R2 [s].
    mjl_zero_tol: sigma_MJL <= tol counts as zero (0 = the paper's exact test).
    approach_tol_mps: a vehicle "moves toward" the other when its velocity along the line of sight exceeds
        this speed [m/s] (0 = the paper's sign test; a small value keeps hover noise from counting).
    """

    def __init__(self, d_iv_m: float, dwell_s: float, mjl_zero_tol: float = 0.0, approach_tol_mps: float = 0.0):
        self.d_iv_m = as_scalar("d_iv_m", d_iv_m, low=0.0, strict_low=True)
        self.dwell_s = as_scalar("dwell_s", dwell_s, low=0.0)
        self.mjl_zero_tol = as_scalar("mjl_zero_tol", mjl_zero_tol, low=0.0)
        self.approach_tol_mps = as_scalar("approach_tol_mps", approach_tol_mps, low=0.0)
        self._sign: bool | None = None
        self._t_sign = 0.0
        self._t_last = -np.inf

    def reset(self) -> None:
        """Forget the dwell-time timer (the next sample starts a new interval)."""
        self._sign = None
        self._t_last = -np.inf

    def atoms(self, t: float, sigma_mjl: float, p_self: np.ndarray, v_self: np.ndarray,
              p_others: np.ndarray, v_others: np.ndarray) -> Atoms:
        """Raw conditions at time ``t`` [s].

        sigma_mjl: value of the mechanical-joint-limit function (>= 0).
        p_self, v_self: this vehicle's position [m] and velocity [m/s], shape (3,).
        p_others, v_others: the neighbours' positions and velocities, shape (k, 3) or (3,).
        """
        t = as_scalar("t", t)
        sigma_mjl = as_scalar("sigma_mjl", sigma_mjl)
        p_self = as_vector("p_self", p_self, 3)
        v_self = as_vector("v_self", v_self, 3)
        p_others = _rows3(p_others, "p_others")
        v_others = _rows3(v_others, "v_others")
        if p_others.shape != v_others.shape:
            raise ShapeError(f"v_others: expected shape {p_others.shape} like p_others, got {v_others.shape}")
        if t < self._t_last:
            raise BoundsError(f"t: time went backwards ({t} < {self._t_last})")
        self._t_last = t
        positive = bool(sigma_mjl > self.mjl_zero_tol)
        if self._sign is None or positive != self._sign:
            self._sign, self._t_sign = positive, t
        settled = (t - self._t_sign) >= self.dwell_s - _TIME_EPS_S
        line = p_others - p_self  # (k, 3), from self toward each neighbour
        dist = np.linalg.norm(line, axis=1)
        near = tuple(bool(d < self.d_iv_m) for d in dist)
        tol = self.approach_tol_mps * dist
        toward = tuple(bool(x > tl) for x, tl in zip(line @ v_self, tol, strict=True))
        other_toward = tuple(bool(x > tl) for x, tl in
                             zip(np.einsum("ij,ij->i", v_others, -line), tol, strict=True))
        return Atoms(positive, bool(settled), near, toward, other_toward)


@dataclass(frozen=True)
class Switch:
    """One change of state: time [s], previous and new state names."""

    t: float
    source: str
    target: str


class Supervisor:
    """Runs an automaton on measured signals: the supervisor on board one UAVM (seed 000 section V-C).

    The automaton is checked at construction (:func:`check_automaton`); an inconsistent, incomplete or
    rule-violating table raises ModelError.
    """

    def __init__(self, automaton: Automaton, monitor: RuleMonitor, n_neighbors: int = 1):
        report = check_automaton(automaton, n_neighbors)
        if not report.ok:
            raise ModelError(
                f"automaton: not a valid supervisor (overlaps {len(report.overlaps)}, gaps {len(report.gaps)}, "
                f"rule violations {len(report.rule_violations)}, unreachable {report.unreachable}, "
                f"dead transitions {report.dead_transitions})")
        self.automaton = automaton
        self.monitor = monitor
        self.n_neighbors = n_neighbors
        self.state_name = automaton.initial
        self.switches: list[Switch] = []
        self.last_rules: Rules | None = None

    @property
    def state(self) -> SupervisorState:
        """The current state of the automaton (its compound behavior and active safety modes)."""
        return self.automaton.states[self.state_name]

    def step(self, t: float, sigma_mjl: float, p_self: np.ndarray, v_self: np.ndarray,
             p_others: np.ndarray, v_others: np.ndarray) -> SupervisorState:
        """Evaluate R1-R4 at time ``t`` and take the transition they select; returns the (new) state.

        Arguments as in :meth:`RuleMonitor.atoms`; the number of neighbours must match ``n_neighbors``.
        """
        atoms = self.monitor.atoms(t, sigma_mjl, p_self, v_self, p_others, v_others)
        if len(atoms.near) != self.n_neighbors:
            raise ShapeError(f"p_others: expected {self.n_neighbors} neighbours, got {len(atoms.near)}")
        rules = rules_from_atoms(atoms)
        self.last_rules = rules
        nxt = self.automaton.next_state(self.state_name, rules)
        if nxt != self.state_name:
            self.switches.append(Switch(float(t), self.state_name, nxt))
            self.state_name = nxt
        return self.state
