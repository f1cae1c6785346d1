"""Shared by the tests of the sanding levels: the 000 §5.2 parameters of the three levels, the
controller's orientation reference R_WN = Rx(π), and random kinematics (fixtures of the same
names)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hrc_drake.control.orientation import rot_x, rotation_from_angles
from hrc_drake.systems.controller.types import Kinematics


N = 6
# 000 §5.2 parameters.
L1 = dict(eps_d=0.002, K_d1=2.5, K_b1=1.6, u1_plus=0.65, W=0.2, H=0.25, M=0.35, m=4.0)
L2 = dict(K_p2=1.5, K_d2=1.8, u2_plus=0.01)
L3 = dict(M3=10.0, C3=70.0, F_th=1.0, u3m_plus=0.01, u3a_plus=0.01, K_p3=2.0, K_d3=4.2)
R_WN = rot_x(math.pi)


def random_kinematics(seed: int = 0, p: np.ndarray | None = None) -> Kinematics:
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(6, N))
    qd = 0.1 * rng.normal(size=N)
    p = np.array([0.5, 0.0, 0.3, 0.02, -0.03, 0.4]) if p is None else np.asarray(p, float)
    R_WT = R_WN @ rotation_from_angles(*p[3:])
    return Kinematics(q=rng.normal(size=N), qd=qd, p=p, pd=J @ qd, J=J,
                      J_n=rng.normal(size=(6, N)), R_WT=R_WT, p_WT=p[:3].copy())


def sign(x):
    return np.sign(x)


@pytest.fixture(scope="session", name="N")
def n_fixture():
    return N


@pytest.fixture(scope="session", name="L1")
def l1_fixture():
    return L1


@pytest.fixture(scope="session", name="L2")
def l2_fixture():
    return L2


@pytest.fixture(scope="session", name="L3")
def l3_fixture():
    return L3


@pytest.fixture(scope="session", name="R_WN")
def r_wn_fixture():
    return R_WN


@pytest.fixture(scope="session", name="random_kinematics")
def random_kinematics_fixture():
    return random_kinematics


@pytest.fixture(scope="session", name="sign")
def sign_fixture():
    return sign
