"""One-side constraints in discrete time (hrc_drake/control/one_side.py): the predictive activation
against the paper's, a violated row, an inactive row."""

from __future__ import annotations

import numpy as np
import pytest

from hrc_drake.control.one_side import OneSideRows, solve_with_one_side_rows
from hrc_drake.control.smc import admittance_rhs, one_side_smc
from hrc_drake.control.superellipsoid import superellipsoid_constraint, superellipsoid_next_tick, superellipsoid_sigma
from hrc_drake.control.task_priority import solve_task_priority


@pytest.fixture(scope="session", name="_push_against_face")
def push_against_face_factory(T_S, AXES, M_EXP, K_B1):
    def _push_against_face(activation: str, F: float, x0: float, steps: int = 600):
        """A unit point (q = tool position, J = I) at rest inside the superellipsoid at x = x0, with an
        admittance (000 Eq 22, M3 = 10, C3 = 70) pushed towards the +x face by F: Level 1 is the
        boundary row alone, Level 3 the admittance. The plant follows the command exactly (the
        integrator of 000 Table 1 lines 32-33). Returns σ_b per tick."""
        M3, C3, u_plus = 10.0, 70.0, 0.65
        p = np.array([x0, 0.0, 0.0])
        v = np.zeros(3)
        Fv = np.array([F, 0.0, 0.0])
        out = []
        for _ in range(steps):
            s, g = superellipsoid_constraint(p, np.zeros(3), np.eye(3), *AXES, M_EXP)
            phi = np.array([s + K_B1 * g @ v])
            A3 = M3 * np.eye(3)
            b3 = admittance_rhs(Fv, C3, v, 0.01)
            if activation == "paper":
                A1, b1 = one_side_smc(phi, (K_B1 * g)[None, :], 1.0, u_plus)
                qdd = solve_task_priority([(A1, b1), (A3, b3)], 3).qdd
            else:
                f, l = superellipsoid_next_tick(p, v, np.zeros(3), np.zeros(3), np.eye(3), *AXES, M_EXP, K_B1, T_S)
                rows = OneSideRows(phi=phi, phi_free=np.array([f]), L=l[None, :], T_s=T_S,
                                   reach_rate=np.array([u_plus]))
                res, active = solve_with_one_side_rows([(np.zeros((1, 3)), np.zeros(1)), (A3, b3)],
                                                       [rows, None], 3)
                qdd = res.qdd
            v = v + T_S * qdd
            p = p + T_S * v
            out.append(superellipsoid_sigma(p, np.zeros(3), *AXES, M_EXP))
        return np.array(out)

    return _push_against_face


@pytest.mark.parametrize("F, x0", [(2.0, 0.15), (10.0, 0.0), (30.0, 0.0), (30.0, 0.18), (100.0, -0.1)])
def test_predictive_activation_keeps_the_boundary_under_any_push(F, x0, _push_against_face):
    """The push enters only through the prediction error (one_side.py, P3), zero here: σ_b <= 0
    for any force (the admittance reaches F/C3 = 1.4 m/s at 100 N)."""
    sigma = _push_against_face("predictive", F, x0)
    assert np.max(sigma) <= 1e-9
    assert np.max(sigma[-50:]) > -0.05           # the tool is held at the face, not far inside


def test_paper_activation_lets_a_push_through_in_discrete_time(_push_against_face, T_S):
    """000 Eq 17 in discrete time: with φ_b <= 0 the row is empty for a whole tick and the
    admittance kicks φ_b by K_b1 |∇σ| F T_s / M_3; at 10 N that is far beyond T_s u⁺."""
    sigma = _push_against_face("paper", 10.0, 0.0)
    assert np.max(sigma) > 10 * T_S * 0.65


def test_a_violated_row_returns_at_the_reaching_rate_then_holds(T_S):
    rows = OneSideRows(phi=np.array([0.05]), phi_free=np.array([0.05]), L=np.array([[1.0, 0.0]]),
                       T_s=T_S, reach_rate=np.array([0.65]))
    res, active = solve_with_one_side_rows([(np.zeros((1, 2)), np.zeros(1))], [rows], 2)
    assert active[0][0]
    assert rows.predicted(res.qdd)[0] == pytest.approx(0.05 - T_S * 0.65)
    rows.phi[0] = rows.phi_free[0] = 0.003          # within one tick of the band: exactly to 0
    res, _ = solve_with_one_side_rows([(np.zeros((1, 2)), np.zeros(1))], [rows], 2)
    assert rows.predicted(res.qdd)[0] == pytest.approx(0.0, abs=1e-12)


def test_an_inactive_row_stays_out_of_the_way(T_S):
    """A row that the command would not violate takes no degree of freedom: the lower level is
    solved exactly, including towards the constraint."""
    rows = OneSideRows(phi=np.array([-0.5]), phi_free=np.array([-0.5]), L=np.array([[1.0, 0.0]]),
                       T_s=T_S, reach_rate=np.array([0.65]))
    lower = (np.eye(2), np.array([3.0, -1.0]))
    res, active = solve_with_one_side_rows([(np.zeros((1, 2)), np.zeros(1)), lower], [rows, None], 2)
    assert not active[0][0] and np.allclose(res.qdd, [3.0, -1.0])
    lower = (np.eye(2), np.array([80.0, -1.0]))      # would cross φ = 0 within the tick
    res, active = solve_with_one_side_rows([(np.zeros((1, 2)), np.zeros(1)), lower], [rows, None], 2)
    assert active[0][0] and rows.predicted(res.qdd)[0] == pytest.approx(0.0, abs=1e-12)
    assert res.qdd[1] == pytest.approx(-1.0)          # the other direction is untouched
