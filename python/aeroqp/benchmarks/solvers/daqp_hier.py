"""DAQP's hierarchical mode (a bare strict-priority solver), its levels built from Pinocchio Jacobians.

Per step: Pinocchio forward kinematics + world-aligned frame Jacobian of the peer model, numpy assembly of
the four levels into one stacked row block, and one ``daqp.solve`` call with ``break_points``. Level 0 (the
joint position and velocity limits) is hard; DAQP softens every lower level and solves the hierarchy of
least-distance problems in C. Note: DAQP normalises each row, so an infeasible level is minimised in a
row-normalised, not a plain, least-squares sense.
"""

from __future__ import annotations

import daqp
import numpy as np
import pinocchio as pin

from ..problem import GAIN_EE_PER_S, GAIN_POSTURE_PER_S, GAIN_YAW_PER_S, Problem, position_limit_bounds

_INEQUALITY = 0
_EQUALITY = 5


class DaqpHierarchical:
    """Limits > EE pose > yaw > posture, one ``daqp.solve`` per step."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.model = pin.buildModelFromXML(problem.urdf_text)
        self.data = self.model.createData()
        self.fid = self.model.getFrameId("ee")
        n, n_arm = problem.n, problem.chain.n_arm
        m = n + 6 + 1 + n_arm
        self.A = np.zeros((m, n))
        self.A[:n] = np.eye(n)
        self.A[n + 6, 3] = 1.0
        self.A[n + 7 :, 4:] = np.eye(n_arm)
        self.upper = np.empty(m)
        self.lower = np.empty(m)
        self.sense = np.full(m, _EQUALITY, dtype=np.int32)
        self.sense[:n] = _INEQUALITY
        self.break_points = np.array([n, n + 6, n + 7, m], dtype=np.int32)
        self.yaw0 = problem.q0[3]
        self.q_arm0 = problem.q0[4:]

    def step(self, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
        """Actuated velocities v (n,; m/s, rad/s) at configuration q (n,; peer order), target pose (4 x 4, m)."""
        p, n = self.problem, self.problem.n
        J = pin.computeFrameJacobian(self.model, self.data, q, self.fid, pin.LOCAL_WORLD_ALIGNED)
        T_ee = self.data.oMf[self.fid]
        lo, hi = position_limit_bounds(p, q)
        self.lower[:n] = lo
        self.upper[:n] = hi
        self.A[n : n + 6] = J
        e = self.upper[n : n + 6]
        e[:3] = T_world_target[:3, 3] - T_ee.translation
        e[3:] = pin.log3(T_world_target[:3, :3] @ T_ee.rotation.T)
        e *= GAIN_EE_PER_S
        self.upper[n + 6] = GAIN_YAW_PER_S * (self.yaw0 - q[3])
        self.upper[n + 7 :] = GAIN_POSTURE_PER_S * (self.q_arm0 - q[4:])
        self.lower[n:] = self.upper[n:]
        x, _, exitflag, _ = daqp.solve(None, None, self.A, self.upper, self.lower, self.sense, self.break_points)
        if exitflag < 0:
            raise RuntimeError(f"daqp hierarchical solve failed with exit flag {exitflag}")
        return x


def make(problem: Problem) -> DaqpHierarchical:
    """The DAQP-hierarchical solver of ``problem``."""
    return DaqpHierarchical(problem)
