"""The papers' Denavit-Hartenberg tables as verified mappings onto the canonical joint convention.

Pure numpy (no pydrake import).

Convention: standard DH, one link transform per row,

    T_i(θ_i) = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i),      T_dh(θ) = T_1 ··· T_n,

with θ_i = q_dh,i + (the table's own θ offset of row i). ``q_dh`` are the joint variables written
``q_i`` in the paper's table.

Canonical joint convention (COMMON.md): for each robot the joint values are the manufacturer's
axis angles, which are the URDF joint values of the robot data in ``hrc_drake/robots/data/`` and
of the generated models in ``models/``. Each table carries its documented mapping onto them,

    q_dh = q + joint_offset,

and two constant rigid transforms (verified by ``../shared/robot-data/fk_check.py`` and by
``tests/robots/test_dh.py`` against the generated Drake model):

    X_BD   pose of the DH base frame D in the URDF base frame B,
    X_FE   pose of the DH end frame E in the URDF flange frame F (``flange_frame``),

so that ``X_BE(q) = X_BD · T_dh(q_dh(q) + θ_offset)`` (``DhTable.forward``) and the URDF flange is
``X_BF(q) = X_BE(q) · X_FE⁻¹`` (``DhTable.forward_flange``). In the notation of
``../shared/robot-data/README.md`` (T_urdf = X · T_dh · Y): X = X_BD (``DhTable.X``) and
Y = X_FE⁻¹ (``DhTable.Y``). The generated model has a frame named ``end_frame`` that coincides
with E.

Tables (see ``DH_TABLES``):

``kr6_000``  KR6 R900 sixx, 000_a0458bdf489b65e5.txt Table 2, d_tool = 0.08 m.
    The paper writes θ_i = q_i, but the table reproduces the robot only with
    q_dh = q + (0, π, −π/2, 0, 0, 0): its joint-2/3 zero is a different reference than the KUKA
    axis angles (at q_dh = 0 the upper arm points horizontally backwards and the forearm straight
    up, i.e. KUKA A2 = −180°, A3 = +90°). We read the table's q as these shifted variables and
    keep the canonical q = KUKA axis angles everywhere else. X_BD = Rx(π) (DH base at the URDF
    base origin, z down, hence d1 = −0.4). E is ``tool0`` moved d_tool along its z axis
    (tool0 = flange · Ry(π/2), z out of the flange).
``kr6_003``  KR6 R900 sixx, 003_add137451ab957de.txt Table 3 (the "STR"), d_tool = 0.06 m,
    table offset θ3 = q3 − π/2; q_dh = q (the table's q are the KUKA axis angles).
    X_BD = Rx(π). E is ``tool0 · Rz(π)`` moved d_tool along its z axis. Compared with
    ``kr6_000`` the end frame is turned by π about the tool axis and d_tool differs; with equal
    d_tool both tables give the same flange pose, and ``kr6_000``'s raw table evaluated at
    q_B + (0, π, −π/2, 0, 0, 0) equals ``kr6_003``'s raw table at q_B (positions; rotations up to
    the end Rz(π)).
``iiwa_003`` LBR iiwa 14 R820, 003 Table 4 (the "WR"), offsets π on joints 1, 2, 4, 6; q_dh = q.
    X_BD = identity. d7 = 0.152 m in the table, but the URDF distance from the joint-6 axis to
    the flange (``iiwa_link_ee_kuka``) is 0.081 + 0.045 = 0.126 m: the remaining 0.026 m are a
    flange adapter the URDF does not have. The generated model carries it as the link
    ``iiwa_adapter`` and E = flange · Tz(d7 − 0.126) · Rx(π/2) (frame ``iiwa_adapter_end``).
    (The caption of Table 4 repeats "d_tool = 0.06", which does not appear in the table; we
    ignore it.)

The Sawyer has no DH table in the papers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

PI = np.pi


def rot_x(angle: float) -> np.ndarray:
    """3x3 rotation about x by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """3x3 rotation about y by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """3x3 rotation about z by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def transform(R: np.ndarray | None = None, p: np.ndarray | tuple = (0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous transform from a rotation R (3x3, default identity) and a translation p (m)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of a 4x4 rigid transform."""
    Ti = np.eye(4)
    Ti[:3, :3] = T[:3, :3].T
    Ti[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return Ti


def dh_link(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH link transform T = Rz(θ) Tz(d) Tx(a) Rx(α) (4x4)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _vec(values) -> np.ndarray:
    out = np.array(values, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class DhTable:
    """One paper's DH table with its mapping onto the canonical (URDF) joint convention.

    Attributes:
        name: key in ``DH_TABLES``.
        robot: robot key of ``hrc_drake.robots.loading`` ("kr6", "iiwa14").
        source: paper file and table.
        d, a, alpha: DH parameters per row (m, m, rad).
        theta_offset: the table's own θ offsets (θ_i = q_dh,i + theta_offset_i), rad.
        joint_offset: the mapping q_dh = q + joint_offset from canonical joint values q, rad.
        X_BD: pose of the DH base frame in the URDF base frame (4x4).
        X_FE: pose of the DH end frame in the URDF flange frame (4x4).
        flange_frame: model frame name of the URDF flange F.
        end_frame: model frame name that coincides with the DH end frame E.
        note: how the mapping was established.
    """

    name: str
    robot: str
    source: str
    d: np.ndarray
    a: np.ndarray
    alpha: np.ndarray
    theta_offset: np.ndarray
    joint_offset: np.ndarray
    X_BD: np.ndarray
    X_FE: np.ndarray
    flange_frame: str
    end_frame: str
    note: str = field(default="", compare=False)

    @property
    def num_joints(self) -> int:
        return len(self.d)

    @property
    def X(self) -> np.ndarray:
        """Base transform X of T_flange = X · T_dh · Y (= X_BD)."""
        return self.X_BD

    @property
    def Y(self) -> np.ndarray:
        """Tool transform Y of T_flange = X · T_dh · Y (= X_FE⁻¹, the flange in the DH end frame)."""
        return inverse(self.X_FE)

    def to_dh(self, q: np.ndarray) -> np.ndarray:
        """Paper joint variables q_dh (the table's q_i) from canonical joint values q (rad)."""
        return np.asarray(q, dtype=float) + self.joint_offset

    def from_dh(self, q_dh: np.ndarray) -> np.ndarray:
        """Canonical joint values q from the paper's joint variables q_dh (rad)."""
        return np.asarray(q_dh, dtype=float) - self.joint_offset

    def theta(self, q: np.ndarray) -> np.ndarray:
        """DH angles θ_i = q_dh,i + theta_offset_i for canonical joint values q (rad)."""
        return self.to_dh(q) + self.theta_offset

    def dh_forward(self, q_dh: np.ndarray) -> np.ndarray:
        """T_dh: pose of the DH end frame in the DH base frame for paper joint variables q_dh (4x4)."""
        q_dh = np.asarray(q_dh, dtype=float)
        if q_dh.shape != (self.num_joints,):
            raise ValueError(f"{self.name}: expected {self.num_joints} joint values, got shape {q_dh.shape}")
        T = np.eye(4)
        for th, d, a, al in zip(q_dh + self.theta_offset, self.d, self.a, self.alpha):
            T = T @ dh_link(th, d, a, al)
        return T

    def forward(self, q: np.ndarray) -> np.ndarray:
        """X_BE: DH end frame in the URDF base frame for canonical joint values q (4x4)."""
        return self.X_BD @ self.dh_forward(self.to_dh(q))

    def forward_flange(self, q: np.ndarray) -> np.ndarray:
        """X_BF: URDF flange frame (``flange_frame``) in the URDF base frame via this table (4x4)."""
        return self.forward(q) @ self.Y



# --- KR6 R900 sixx ------------------------------------------------------------------------------

#: KR6 URDF distance from the joint-6 DH origin (wrist point) to the flange, m (joint_a6 origin x).
KR6_WRIST_TO_FLANGE = 0.08
#: iiwa URDF distance from the joint-6 axis to the flange iiwa_link_ee_kuka (0.081 + 0.045), m.
IIWA_JOINT6_TO_FLANGE = 0.126
#: The 003 iiwa table's d7, m (Table 4).
IIWA_003_D7 = 0.152

# tool0 = flange · Ry(π/2) in the KR6 URDF (fixed joint flange-tool0).
_R_FLANGE_TOOL0 = rot_y(PI / 2)


def kr6_table_000(d_tool: float = 0.08) -> DhTable:
    """KR6 table of 000_a0458bdf489b65e5.txt Table 2 (d_tool = 0.08 m in the paper).

    Mapping q_dh = q + (0, π, −π/2, 0, 0, 0); X_BD = Rx(π); X_FE = [Ry(π/2), (d_tool, 0, 0)]
    (tool0 orientation, d_tool along the tool0 z axis = flange x axis).
    """
    return DhTable(
        name="kr6_000",
        robot="kr6",
        source="000_a0458bdf489b65e5.txt Table 2",
        d=_vec([-0.4, 0.0, 0.0, -0.42, 0.0, -KR6_WRIST_TO_FLANGE - d_tool]),
        a=_vec([0.025, -0.455, -0.035, 0.0, 0.0, 0.0]),
        alpha=_vec([PI / 2, 0.0, -PI / 2, PI / 2, -PI / 2, PI]),
        theta_offset=_vec([0.0] * 6),
        joint_offset=_vec([0.0, PI, -PI / 2, 0.0, 0.0, 0.0]),
        X_BD=_vec(transform(rot_x(PI))),
        X_FE=_vec(transform(_R_FLANGE_TOOL0, (d_tool, 0.0, 0.0))),
        flange_frame="flange",
        end_frame="dh000_end",
        note="table's theta_i = q_i read with q_i = KUKA axis angle + (0, pi, -pi/2, 0, 0, 0) (fk_check.py)",
    )


def kr6_table_003(d_tool: float = 0.06) -> DhTable:
    """KR6 ("STR") table of 003_add137451ab957de.txt Table 3 (d_tool = 0.06 m in the paper).

    Own offset θ3 = q3 − π/2; mapping q_dh = q; X_BD = Rx(π);
    X_FE = [Ry(π/2)·Rz(π), (d_tool, 0, 0)] (tool0 turned by π about its z axis, d_tool along it).
    """
    return DhTable(
        name="kr6_003",
        robot="kr6",
        source="003_add137451ab957de.txt Table 3",
        d=_vec([-0.4, 0.0, 0.0, -0.42, 0.0, -KR6_WRIST_TO_FLANGE - d_tool]),
        a=_vec([0.025, 0.455, 0.035, 0.0, 0.0, 0.0]),
        alpha=_vec([PI / 2, 0.0, PI / 2, -PI / 2, PI / 2, PI]),
        theta_offset=_vec([0.0, 0.0, -PI / 2, 0.0, 0.0, 0.0]),
        joint_offset=_vec([0.0] * 6),
        X_BD=_vec(transform(rot_x(PI))),
        X_FE=_vec(transform(_R_FLANGE_TOOL0 @ rot_z(PI), (d_tool, 0.0, 0.0))),
        flange_frame="flange",
        end_frame="dh003_end",
        note="table as printed, q = KUKA axis angles (fk_check.py)",
    )


def iiwa_table_003(d7: float = IIWA_003_D7) -> DhTable:
    """iiwa ("WR") table of 003_add137451ab957de.txt Table 4 (d7 = 0.152 m in the paper).

    Own offsets π on joints 1, 2, 4, 6; mapping q_dh = q; X_BD = identity;
    X_FE = [Rx(π/2), (0, 0, d7 − 0.126)]: the 0.026 m beyond the URDF flange is the adapter.
    """
    return DhTable(
        name="iiwa_003",
        robot="iiwa14",
        source="003_add137451ab957de.txt Table 4",
        d=_vec([0.36, 0.0, 0.42, 0.0, 0.4, 0.0, d7]),
        a=_vec([0.0] * 7),
        alpha=_vec([PI / 2] * 7),
        theta_offset=_vec([PI, PI, 0.0, PI, 0.0, PI, 0.0]),
        joint_offset=_vec([0.0] * 7),
        X_BD=_vec(np.eye(4)),
        X_FE=_vec(transform(rot_x(PI / 2), (0.0, 0.0, d7 - IIWA_JOINT6_TO_FLANGE))),
        flange_frame="iiwa_link_ee_kuka",
        end_frame="iiwa_adapter_end",
        note="table as printed, q = KUKA axis angles; d7 includes a 0.026 m adapter (fk_check.py)",
    )


#: The papers' tables with their default tool lengths, keyed by name.
DH_TABLES: dict[str, DhTable] = {
    t.name: t for t in (kr6_table_000(), kr6_table_003(), iiwa_table_003())
}

#: Offset that maps the 003 KR6 variables onto the 000 ones: q_dh,000 = q_dh,003 + this.
KR6_000_FROM_003_OFFSET = _vec([0.0, PI, -PI / 2, 0.0, 0.0, 0.0])
