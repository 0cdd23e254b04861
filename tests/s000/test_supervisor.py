"""Supervisor of seed 000 section VII-A: consistency and completeness by enumeration, rules R1-R4, dwell and
hysteresis, against an independent re-implementation of the rules."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aeroqp.behaviors import (
    EEC_MJL,
    FOV_MJL,
    IV_FOV_MJL,
    Atoms,
    Automaton,
    CompoundBehavior,
    RuleMonitor,
    Rules,
    StateKind,
    Supervisor,
    SupervisorState,
    Transition,
    check_automaton,
    enumerate_atoms,
    paper_automaton,
    rules_from_atoms,
)
from aeroqp.errors import BoundsError, EmptyLevelError, ModelError, NonFiniteError, ShapeError, UnknownNameError


@pytest.mark.parametrize("functional", [EEC_MJL, FOV_MJL])
@pytest.mark.parametrize("inter_vehicle", [False, True])
@pytest.mark.parametrize("n_neighbors", [1, 2])
def test_paper_automata_are_consistent_and_complete(functional, inter_vehicle, n_neighbors):
    automaton = paper_automaton(functional, inter_vehicle=inter_vehicle)
    report = check_automaton(automaton, n_neighbors)
    assert report.consistent and report.complete and report.ok
    assert not report.rule_violations
    assert report.n_cases == len(automaton.states) * 2 ** (2 + 3 * n_neighbors)
    assert len(automaton.states) == (4 if inter_vehicle else 2)


def test_paper_states_and_their_compound_behaviors():
    automaton = paper_automaton(FOV_MJL, inter_vehicle=True)
    assert automaton.initial == "FoV+MJL"
    assert set(automaton.states) == {"FoV+MJL", "MJL+FoV", "IV+FoV+MJL", "IV+MJL+FoV"}
    assert automaton.states["IV+FoV+MJL"].behavior.levels == IV_FOV_MJL.levels
    assert automaton.states["FoV+MJL"].kind is StateKind.FUNCTIONAL
    assert all(automaton.states[s].kind is StateKind.SAFETY for s in ("MJL+FoV", "IV+FoV+MJL", "IV+MJL+FoV"))
    uavm1 = paper_automaton(EEC_MJL, inter_vehicle=False)
    assert [s.behavior.levels for s in uavm1.states.values()] == [(("EEC",), ("MJL",)), (("MJL",), ("EEC",))]


def _expected_rules(atoms: Atoms) -> Rules:
    # seed 000 section VII-A written out directly for one neighbour
    near, v1, v2 = atoms.near[0], atoms.self_approaching[0], atoms.other_approaching[0]
    return Rules(r1=atoms.mjl_positive and atoms.mjl_settled, r2=not atoms.mjl_positive and atoms.mjl_settled,
                 r3=near and (v1 or v2), r4=(not near) and (not v1) and (not v2))


def test_rules_match_the_paper_and_exclude_each_other():
    for atoms in enumerate_atoms(1):
        rules = rules_from_atoms(atoms)
        assert rules == _expected_rules(atoms)
        assert not (rules.r1 and rules.r2) and not (rules.r3 and rules.r4)
    # the hysteresis band: close and separating, or far and approaching, raises neither R3 nor R4
    band = rules_from_atoms(Atoms(False, False, (True,), (False,), (False,)))
    assert not band.r3 and not band.r4
    band = rules_from_atoms(Atoms(False, False, (False,), (True,), (False,)))
    assert not band.r3 and not band.r4


def test_multi_neighbor_rules_are_any_for_raise_all_for_drop():
    for atoms in enumerate_atoms(2):
        rules = rules_from_atoms(atoms)
        singles = [rules_from_atoms(Atoms(atoms.mjl_positive, atoms.mjl_settled, (atoms.near[j],),
                                          (atoms.self_approaching[j],), (atoms.other_approaching[j],)))
                   for j in range(2)]
        assert rules.r3 == any(s.r3 for s in singles)
        assert rules.r4 == all(s.r4 for s in singles)


def _broken(mutate):
    automaton = paper_automaton(FOV_MJL, inter_vehicle=True)
    transitions = mutate(list(automaton.transitions))
    return Automaton(list(automaton.states.values()), automaton.initial, transitions)


def test_checker_detects_a_missing_transition():
    broken = _broken(lambda trs: [tr for tr in trs if tr.label != "R3 and R1"])
    report = check_automaton(broken)
    assert report.consistent and not report.complete and report.gaps
    assert all(state == "FoV+MJL" for state, _ in report.gaps)
    with pytest.raises(ModelError, match="gaps"):
        Supervisor(broken, RuleMonitor(6.0, 1.0))


def test_checker_detects_overlapping_guards():
    extra = Transition("IV+FoV+MJL", "FoV+MJL", lambda r: r.r4, "R4 (duplicate)")
    broken = _broken(lambda trs: trs + [extra])
    report = check_automaton(broken)
    assert not report.consistent and report.overlaps
    with pytest.raises(ModelError):
        broken.next_state("IV+FoV+MJL", Rules(False, False, False, True))


def test_checker_detects_a_wrong_target_and_unreachable_states():
    def retarget(trs):
        return [Transition(tr.source, "MJL+FoV" if tr.label == "R3 and not R1" else tr.target, tr.guard, tr.label)
                for tr in trs]

    report = check_automaton(_broken(retarget))
    assert report.consistent and report.rule_violations
    assert {(s, tgt, exp) for s, _, tgt, exp in report.rule_violations} == {("FoV+MJL", "MJL+FoV", "IV+FoV+MJL")}
    # an isolated state is unreachable and its edges never fire from a reachable state: both are reported
    lonely = CompoundBehavior.parse("FoV")
    automaton = paper_automaton(FOV_MJL, inter_vehicle=False)
    states = list(automaton.states.values()) + [SupervisorState(lonely, frozenset({"IV"}))]
    trs = list(automaton.transitions) + [Transition("FoV", "FoV", lambda r: True, "always")]
    report = check_automaton(Automaton(states, automaton.initial, trs))
    assert "FoV" in report.unreachable and not report.complete


def test_automaton_rejects_unknown_names():
    automaton = paper_automaton(FOV_MJL, inter_vehicle=False)
    with pytest.raises(UnknownNameError):
        Automaton(list(automaton.states.values()), "nope", automaton.transitions)
    with pytest.raises(UnknownNameError):
        Automaton(list(automaton.states.values()), automaton.initial,
                  [Transition("FoV+MJL", "nowhere", lambda r: True, "x")])
    with pytest.raises(ModelError):
        paper_automaton(CompoundBehavior.parse("MJL+FoV"), inter_vehicle=True)
    with pytest.raises(EmptyLevelError):
        CompoundBehavior.parse("FoV++MJL")
    with pytest.raises(ModelError):
        CompoundBehavior.parse("FoV+MJL+FoV")


def _run(sup, samples, dt=0.02, p_other=(0.0, 10.0, 0.0)):
    states = []
    for k, (sigma, p_self, v_self, v_other) in enumerate(samples):
        states.append(sup.step(k * dt, sigma, p_self, v_self, np.array(p_other), v_other).name)
    return states


def test_dwell_time_r1_r2():
    dt, dwell = 0.02, 0.5
    sup = Supervisor(paper_automaton(EEC_MJL, inter_vehicle=False), RuleMonitor(6.0, dwell))
    far, zero = np.zeros(3), np.zeros(3)
    # positive for less than the dwell time: no switch
    sigma = [0.0] * 10 + [0.1] * 20 + [0.0] * 40
    states = _run(sup, [(s, far, zero, zero) for s in sigma], dt)
    assert set(states) == {"EEC+MJL"}
    # positive for longer: switch exactly when the interval [t*, t* + dwell] is covered
    sup = Supervisor(paper_automaton(EEC_MJL, inter_vehicle=False), RuleMonitor(6.0, dwell))
    sigma = [0.0] * 10 + [0.1] * 40 + [0.0] * 60
    states = _run(sup, [(s, far, zero, zero) for s in sigma], dt)
    first_mjl = states.index("MJL+EEC")
    assert first_mjl == 10 + round(dwell / dt)
    back = first_mjl + states[first_mjl:].index("EEC+MJL")
    assert back == 50 + round(dwell / dt)
    assert [(sw.source, sw.target) for sw in sup.switches] == [("EEC+MJL", "MJL+EEC"), ("MJL+EEC", "EEC+MJL")]


def test_inter_vehicle_hysteresis_r3_r4():
    sup = Supervisor(paper_automaton(FOV_MJL, inter_vehicle=True), RuleMonitor(6.0, 0.5))
    toward, still = np.array([0.0, 0.3, 0.0]), np.zeros(3)  # +y: toward the other vehicle at y = 10
    p_other = np.array([0.0, 10.0, 0.0])
    seq = [(3.0, toward, still, "FoV+MJL"),        # 7 m and approaching: band, no switch
           (4.1, still, -toward, "IV+FoV+MJL"),    # 5.9 m, the other vehicle approaching: R3
           (4.2, -toward, still, "IV+FoV+MJL"),    # 5.8 m, separating: band, IV kept
           (3.9, still, still, "FoV+MJL")]         # 6.1 m, nobody moving: R4
    for k, (y, v, v_other, expected) in enumerate(seq):
        assert sup.step(0.02 * k, 0.0, np.array([0.0, y, 0.0]), v, p_other, v_other).name == expected
    assert [(sw.source, sw.target) for sw in sup.switches] == [("FoV+MJL", "IV+FoV+MJL"),
                                                              ("IV+FoV+MJL", "FoV+MJL")]


def test_inter_vehicle_leaves_only_on_r4():
    sup = Supervisor(paper_automaton(FOV_MJL, inter_vehicle=True), RuleMonitor(6.0, 0.5))
    still, away = np.zeros(3), np.array([0.0, -0.3, 0.0])
    p_other = np.array([0.0, 10.0, 0.0])
    seq = [(4.5, -away, still, "IV+FoV+MJL"),   # 5.5 m, self approaching: R3
           (4.0, still, away, "IV+FoV+MJL"),    # 6.0 m but the other one approaching: not R4
           (3.5, away, still, "FoV+MJL"),       # 6.5 m and separating: R4
           (4.2, still, still, "FoV+MJL")]      # 5.8 m, nobody approaching: band, stays functional
    for k, (y, v, v_other, expected) in enumerate(seq):
        assert sup.step(0.02 * k, 0.0, np.array([0.0, y, 0.0]), v, p_other, v_other).name == expected


def _reference_state(iv: bool, mjl: bool, fb: str) -> str:
    if iv:
        return f"IV+MJL+{fb}" if mjl else f"IV+{fb}+MJL"
    return f"MJL+{fb}" if mjl else f"{fb}+MJL"


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.booleans(), st.floats(3.0, 9.0), st.sampled_from([-1, 0, 1]),
                          st.sampled_from([-1, 0, 1])), min_size=1, max_size=80))
def test_supervisor_equals_an_independent_rule_machine(samples):
    """Random signal sequences: the table-driven supervisor equals two flags updated by R1-R4 directly."""
    dt, dwell, d_iv = 0.1, 0.3, 6.0
    sup = Supervisor(paper_automaton(FOV_MJL, inter_vehicle=True), RuleMonitor(d_iv, dwell))
    iv = mjl = False
    sign, t_sign = None, 0.0
    p_other = np.array([0.0, 0.0, 0.0])
    for k, (positive, dist, move_self, move_other) in enumerate(samples):
        t = k * dt
        p_self = np.array([0.0, dist, 0.0])
        v_self = np.array([0.0, 0.2 * move_self, 0.0])  # +y: away from the other vehicle at the origin
        v_other = np.array([0.0, 0.2 * move_other, 0.0])  # +y: toward self
        state = sup.step(t, 0.2 if positive else 0.0, p_self, v_self, p_other, v_other).name
        if sign is None or positive != sign:
            sign, t_sign = positive, t
        settled = t - t_sign >= dwell - 1e-9
        r1, r2 = positive and settled, (not positive) and settled
        approaching = move_self < 0 or move_other > 0
        r3 = dist < d_iv and approaching
        r4 = dist >= d_iv and not approaching
        iv = (not r4) if iv else r3
        mjl = (not r2) if mjl else r1
        assert state == _reference_state(iv, mjl, "FoV")


def test_monitor_rejects_bad_input():
    mon = RuleMonitor(6.0, 1.0)
    z = np.zeros(3)
    with pytest.raises(ShapeError):
        mon.atoms(0.0, 0.0, np.zeros(2), z, z, z)
    with pytest.raises(ShapeError):
        mon.atoms(0.0, 0.0, z, z, np.zeros((2, 3)), np.zeros((1, 3)))
    with pytest.raises(NonFiniteError):
        mon.atoms(0.0, float("nan"), z, z, z, z)
    with pytest.raises(NonFiniteError):
        mon.atoms(0.0, 0.0, z, z, np.array([np.inf, 0, 0]), z)
    mon.atoms(1.0, 0.0, z, z, z, z)
    with pytest.raises(BoundsError, match="backwards"):
        mon.atoms(0.5, 0.0, z, z, z, z)
    with pytest.raises(BoundsError):
        RuleMonitor(0.0, 1.0)
    with pytest.raises(BoundsError):
        RuleMonitor(6.0, -1.0)
    sup = Supervisor(paper_automaton(FOV_MJL, inter_vehicle=True), RuleMonitor(6.0, 1.0))
    with pytest.raises(ShapeError, match="neighbours"):
        sup.step(0.0, 0.0, z, z, np.zeros((2, 3)), np.zeros((2, 3)))
