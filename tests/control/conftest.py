"""Shared by the tests of hrc_drake/control: the Level 1 superellipsoid of the sanding cell (000
§5.2: semi-axes, exponent, K_b1) and a central-difference gradient (fixtures of the same names;
T_S, the controller period, comes from tests/conftest.py)."""

from __future__ import annotations

import numpy as np
import pytest


AXES = (0.2, 0.25, 0.35)
M_EXP = 4.0
K_B1 = 1.6
#: Step of the central differences.
H_FD = 1e-6


def _fd_gradient(f, x: np.ndarray) -> np.ndarray:
    g = np.zeros_like(x)
    for i in range(x.shape[0]):
        dx = np.zeros_like(x)
        dx[i] = H_FD
        g[i] = (f(x + dx) - f(x - dx)) / (2 * H_FD)
    return g


@pytest.fixture(scope="session", name="AXES")
def axes_fixture():
    return AXES


@pytest.fixture(scope="session", name="M_EXP")
def m_exp_fixture():
    return M_EXP


@pytest.fixture(scope="session", name="K_B1")
def k_b1_fixture():
    return K_B1


@pytest.fixture(scope="session", name="H_FD")
def h_fd_fixture():
    return H_FD


@pytest.fixture(scope="session", name="_fd_gradient")
def fd_gradient_fixture():
    return _fd_gradient
