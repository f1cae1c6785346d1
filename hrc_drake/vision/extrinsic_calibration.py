"""Joint extrinsic calibration of eye-to-hand depth cameras against known geometry (pure numpy /
open3d, no Drake).

000 §2.1 and §5.1 locate the workpiece with three Kinect cameras to "around 1 mm"; that needs
the cameras' poses in the robot's frame (their extrinsics) to about a millimetre, which a cell
gets by calibration, not by mounting. The calibration here uses the robot itself as the known
object (its geometry at known joint states), the way a hand-eye calibration uses a target:

Unknowns: every camera's pose X_WC (K cameras) and the poses X_WB of `free` bodies whose shape is
known but whose place is not (the workpiece, standing in the cell during the calibration: seen
by every camera, it ties the cameras to each other). Data: per camera and robot pose, the points
of its depth image in the camera frame, p_C. Residual of a point, on the surface it is matched
to: r = n · (q − c), q = X_WC p_C, c and n the closest point and normal of that surface
(point-to-plane; Chen & Medioni). Surfaces are either `known` (in world: the arm at its joint
state) or belong to a free body (in the body frame, moved by X_WB).

All cameras and free bodies are solved together: one Gauss-Newton problem on 6·(K + B)
unknowns (increments ξ = [ω, v] applied on the left about each unknown's centroid g: q' = g +
Exp(ω)(q − g) + v), rows ∂r/∂ξ_k = [(q − g_k) × n, n] for the point's camera and
−[(c − g_b) × n, n] for a free body's surface, Tukey biweights on r, coarse-to-fine in the
correspondence gate |q − c| and the kernel width. The known surfaces fix the gauge (without them
the cameras and bodies could move together); a free body seen by several cameras couples them, so
a camera that sees little of the arm is still located through the workpiece.

Per camera the result gives the rms residual of its inliers, its information matrix H_k (the
camera's 6 × 6 block of the Gauss-Newton matrix; rotation rows scaled by the rms lever arm of its
inliers, as hrc_drake/vision/icp.py `conditioning`), the condition number of that block and the
1-σ position and rotation uncertainty from the marginal covariance σ_r² (H⁻¹)_kk of the joint
problem (σ_r: the rms residual).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from hrc_drake.vision.icp import IcpStage, so3_exp, tukey_weights
from hrc_drake.vision.synthetic import transform_points


class Surface(Protocol):
    """A surface with closest points: `closest(points)` -> (closest points (N, 3), unit normals
    (N, 3), matched (N,) bool), all in the surface's own frame."""

    def closest(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


class MeshSurface:
    """A triangle mesh as a `Surface`, with open3d's RaycastingScene (exact closest point on the
    triangles, the triangle's normal). Every query matches."""

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray) -> None:
        import open3d as o3d

        self.vertices = np.asarray(vertices, float)
        self.triangles = np.asarray(triangles, np.int64)
        if len(self.triangles) == 0:
            raise ValueError("MeshSurface: a mesh without triangles")
        mesh = o3d.t.geometry.TriangleMesh()
        mesh.vertex.positions = o3d.core.Tensor(self.vertices.astype(np.float32))
        mesh.triangle.indices = o3d.core.Tensor(self.triangles.astype(np.int32))
        self._scene = o3d.t.geometry.RaycastingScene()
        self._scene.add_triangles(mesh)

    def closest(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        import open3d as o3d

        q = np.ascontiguousarray(points, np.float32)
        if len(q) == 0:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, bool)
        ans = self._scene.compute_closest_points(o3d.core.Tensor(q))
        n = ans["primitive_normals"].numpy().astype(float)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        return ans["points"].numpy().astype(float), n, np.ones(len(q), bool)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Unsigned distance of every point to the mesh (m)."""
        import open3d as o3d

        q = np.ascontiguousarray(points, np.float32)
        if len(q) == 0:
            return np.zeros(0)
        return self._scene.compute_distance(o3d.core.Tensor(q)).numpy().astype(float)


class GridSurface:
    """A `hrc_drake.vision.workpiece_model.ClosestPointGrid` as a `Surface` (a workpiece model's
    grid: matches only within its margin of the surface)."""

    def __init__(self, grid) -> None:
        self.grid = grid

    def closest(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.grid.lookup(np.asarray(points, float))


@dataclass
class Observation:
    """The points of one camera's image, to be matched to one surface.

    camera: index of the camera. points_C: (N, 3) in the camera frame (m). surface: the surface,
    in world when body is None (known geometry, e.g. the arm at its joint state), else in the
    frame of free body `body`."""

    camera: int
    points_C: np.ndarray
    surface: Surface
    body: int | None = None


#: Default stages of the calibration: from a few centimetres (errors of ~0.3° at 2 m and 5 mm)
#: down to the depth noise.
CALIBRATION_STAGES: tuple[IcpStage, ...] = (IcpStage(0.05, 0.03, 5), IcpStage(0.02, 0.01, 5),
                                            IcpStage(0.01, 0.006, 6))


@dataclass
class CameraSolution:
    """Calibration of one camera.

    X_WC: 4×4 estimated pose. rmse: rms point-to-plane residual of its inliers (m). inliers:
    points with a non-zero weight at the last stage (all surfaces). lever: rms distance of the
    inliers from the camera's centroid g (m). information: 6×6 block of the camera in the
    Gauss-Newton matrix at the solution, rotation rows and columns scaled by `lever`, divided by
    the inliers (dimensionless; eigenvalues near 0 = a motion the data does not constrain).
    eigenvalues: its eigenvalues (ascending). condition: largest / smallest. sigma_position (m),
    sigma_rotation (rad): 1-σ of the camera's translation and rotation from the joint problem's
    marginal covariance rmse² (H⁻¹)_kk (largest axis)."""

    X_WC: np.ndarray
    rmse: float
    inliers: int
    lever: float
    information: np.ndarray
    eigenvalues: np.ndarray
    condition: float
    sigma_position: float
    sigma_rotation: float


@dataclass
class ExtrinsicSolution:
    """Outcome of `solve_extrinsics`: cameras, free-body poses X_WB, iterations, converged."""

    cameras: list[CameraSolution]
    bodies: list[np.ndarray] = field(default_factory=list)
    iterations: int = 0
    converged: bool = False


def _increment(xi: np.ndarray, g: np.ndarray) -> np.ndarray:
    """4×4 of q' = g + Exp(ω)(q − g) + v, ξ = [ω, v]."""
    R = so3_exp(xi[:3])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = g - R @ g + xi[3:]
    return T


def _centroids(observations: list[Observation], X_WC: list[np.ndarray], X_WB: list[np.ndarray]
               ) -> tuple[np.ndarray, np.ndarray]:
    """The points about which the increments turn: per camera the centroid of its points in
    world (its position if it has none), per free body its origin."""
    K = len(X_WC)
    gc = np.zeros((K, 3))
    cnt = np.zeros(K)
    for o in observations:
        if len(o.points_C):
            gc[o.camera] += transform_points(X_WC[o.camera], o.points_C).sum(axis=0)
            cnt[o.camera] += len(o.points_C)
    gc = np.where(cnt[:, None] > 0, gc / np.maximum(cnt, 1)[:, None], np.array([X[:3, 3] for X in X_WC]))
    gb = np.array([X[:3, 3] for X in X_WB]).reshape(len(X_WB), 3)
    return gc, gb


def _accumulate(H: np.ndarray, b: np.ndarray, K: int, o: Observation, sel: np.ndarray, w: np.ndarray,
                r: np.ndarray, Jc: np.ndarray, Jb: np.ndarray | None) -> None:
    """Adds the rows `sel` of one observation to the Gauss-Newton system (H, b): its camera's
    block, and with a free body the body's block and the coupling between them."""
    k = 6 * o.camera
    Jc, ws, rs = Jc[sel], w[sel], r[sel]
    Jcw = Jc * ws[:, None]
    H[k:k + 6, k:k + 6] += Jcw.T @ Jc
    b[k:k + 6] -= Jcw.T @ rs
    if Jb is not None:
        j = 6 * (K + o.body)
        Jb = Jb[sel]
        Jbw = Jb * ws[:, None]
        H[k:k + 6, j:j + 6] += Jcw.T @ Jb
        H[j:j + 6, k:k + 6] += Jb.T @ Jcw
        H[j:j + 6, j:j + 6] += Jbw.T @ Jb
        b[j:j + 6] -= Jbw.T @ rs


def _rows(obs: list[Observation], X_WC: list[np.ndarray], X_WB: list[np.ndarray], g_cam: np.ndarray,
          g_body: np.ndarray, stage: IcpStage):
    """Per observation: (weights, residuals, camera Jacobian rows, body Jacobian rows or None)."""
    out = []
    for o in obs:
        q = transform_points(X_WC[o.camera], o.points_C)
        if o.body is None:
            c, n, ok = o.surface.closest(q)
        else:
            X = X_WB[o.body]
            X_BW = np.linalg.inv(X)
            c_B, n_B, ok = o.surface.closest(transform_points(X_BW, q))
            c = transform_points(X, c_B)
            n = n_B @ X[:3, :3].T
        d = q - c
        r = np.einsum("ij,ij->i", d, n)
        w = tukey_weights(r, stage.kernel) * (ok & (np.einsum("ij,ij->i", d, d) <= stage.gate ** 2))
        Jc = np.hstack([np.cross(q - g_cam[o.camera], n), n])
        Jb = None if o.body is None else -np.hstack([np.cross(c - g_body[o.body], n), n])
        out.append((w, r, Jc, Jb, q))
    return out


def solve_extrinsics(observations: list[Observation], X_WC0: list[np.ndarray],
                     X_WB0: list[np.ndarray] = (), stages: tuple[IcpStage, ...] = CALIBRATION_STAGES,
                     tol: float = 1e-7, min_inliers: int = 50) -> ExtrinsicSolution:
    """Joint Gauss-Newton of all cameras (and free bodies) from X_WC0 (and X_WB0); see the module
    docstring. At each stage's start the points farther than twice its gate are dropped (fewer
    closest-point queries in its iterations). Raises ValueError on
    bad input; a camera with fewer than `min_inliers` inliers is kept where it is and reported
    with zero information (condition inf)."""
    K = len(X_WC0)
    B = len(X_WB0)
    for o in observations:
        if not (0 <= o.camera < K):
            raise ValueError(f"observation of camera {o.camera}: only {K} cameras")
        if o.body is not None and not (0 <= o.body < B):
            raise ValueError(f"observation on body {o.body}: only {B} free bodies")
        if not np.all(np.isfinite(o.points_C)):
            raise ValueError(f"observation of camera {o.camera}: non-finite points")
    X_WC = [np.array(X, float) for X in X_WC0]
    X_WB = [np.array(X, float) for X in X_WB0]
    n_par = 6 * (K + B)

    def centroids():
        return _centroids(observations, X_WC, X_WB)

    iterations, converged = 0, False
    active = np.ones(K + B, bool)
    for st in stages:
        # Points farther than twice the gate at the stage's start cannot come within it during
        # the stage (its increments are below the gate): only the others are matched again.
        g_cam, g_body = centroids()
        stage_obs = []
        for (w, r, Jc, Jb, q), o in zip(_rows(observations, X_WC, X_WB, g_cam, g_body,
                                              IcpStage(2.0 * st.gate, 1e9, 1)), observations):
            keep = w > 0
            stage_obs.append(o if keep.all() else Observation(o.camera, o.points_C[keep], o.surface, o.body))
        for _ in range(st.iterations):
            g_cam, g_body = centroids()
            H = np.zeros((n_par, n_par))
            b = np.zeros(n_par)
            n_in = np.zeros(K + B, int)
            for (w, r, Jc, Jb, _), o in zip(_rows(stage_obs, X_WC, X_WB, g_cam, g_body, st), stage_obs):
                sel = w > 0
                if not sel.any():
                    continue
                _accumulate(H, b, K, o, sel, w, r, Jc, Jb)
                n_in[o.camera] += int(sel.sum())
                if Jb is not None:
                    n_in[K + o.body] += int(sel.sum())
            active = n_in >= min_inliers
            idx = np.flatnonzero(np.repeat(active, 6))
            if len(idx) == 0:
                break
            Hs = H[np.ix_(idx, idx)]
            lam = 1e-9 * np.trace(Hs) + 1e-12
            xi = np.zeros(n_par)
            xi[idx] = np.linalg.solve(Hs + lam * np.eye(len(idx)), b[idx])
            for k in range(K):
                if active[k]:
                    X_WC[k] = _increment(xi[6 * k:6 * k + 6], g_cam[k]) @ X_WC[k]
            for j in range(B):
                if active[K + j]:
                    X_WB[j] = _increment(xi[6 * (K + j):6 * (K + j) + 6], g_body[j]) @ X_WB[j]
            iterations += 1
            step = np.abs(xi).reshape(-1, 6)
            converged = bool(np.all(step[:, :3] < tol) and np.all(step[:, 3:] < tol))
            if converged:
                break
    return ExtrinsicSolution(_report(observations, X_WC, X_WB, stages[-1], min_inliers),
                             X_WB, iterations, converged)


def _report(observations, X_WC, X_WB, stage, min_inliers) -> list[CameraSolution]:
    """Per-camera residuals, information and marginal uncertainty at the solution."""
    K, B = len(X_WC), len(X_WB)
    n_par = 6 * (K + B)
    gc, gb = _centroids(observations, X_WC, X_WB)
    H = np.zeros((n_par, n_par))
    ss = np.zeros(K)
    n_in = np.zeros(K, int)
    lev = np.zeros(K)
    for (w, r, Jc, Jb, q), o in zip(_rows(observations, X_WC, X_WB, gc, gb, stage), observations):
        sel = w > 0
        if not sel.any():
            continue
        _accumulate(H, np.zeros(n_par), K, o, sel, w, r, Jc, Jb)
        ss[o.camera] += float(np.sum(r[sel] ** 2))
        n_in[o.camera] += int(sel.sum())
        lev[o.camera] += float(np.sum(np.sum((q[sel] - gc[o.camera]) ** 2, axis=1)))
    est = np.ones(K + B, bool)
    for k in range(K):
        est[k] = n_in[k] >= min_inliers
    idx = np.flatnonzero(np.repeat(est, 6))
    cov = np.full((n_par, n_par), np.nan)
    if len(idx):
        Hs = H[np.ix_(idx, idx)]
        try:
            cov[np.ix_(idx, idx)] = np.linalg.inv(Hs + (1e-12 * np.trace(Hs) + 1e-18) * np.eye(len(idx)))
        except np.linalg.LinAlgError:
            pass
    out = []
    for k in range(K):
        n = int(n_in[k])
        rmse = float(np.sqrt(ss[k] / n)) if n else float("inf")
        L = float(np.sqrt(lev[k] / n)) if n else 1.0
        Hk = H[6 * k:6 * k + 6, 6 * k:6 * k + 6]
        S = np.diag([L, L, L, 1.0, 1.0, 1.0])
        info = S @ Hk @ S / max(n, 1)
        ev = np.linalg.eigvalsh(0.5 * (info + info.T)) if n else np.zeros(6)
        cond = float(ev[-1] / ev[0]) if n >= min_inliers and ev[0] > 0 else float("inf")
        C = cov[6 * k:6 * k + 6, 6 * k:6 * k + 6]
        if n >= min_inliers and np.all(np.isfinite(C)):
            s2 = rmse ** 2
            sig_r = float(np.sqrt(max(np.linalg.eigvalsh(C[:3, :3]).max(), 0.0) * s2))
            sig_p = float(np.sqrt(max(np.linalg.eigvalsh(C[3:, 3:]).max(), 0.0) * s2))
        else:
            sig_r = sig_p = float("inf")
        out.append(CameraSolution(X_WC[k], rmse, n, L, info, ev, cond, sig_p, sig_r))
    return out


def pose_difference(X_a: np.ndarray, X_b: np.ndarray) -> tuple[float, float]:
    """(|p_a − p_b| m, angle of R_aᵀ R_b rad) of two 4×4 poses."""
    dp = float(np.linalg.norm(X_a[:3, 3] - X_b[:3, 3]))
    c = (np.trace(X_a[:3, :3].T @ X_b[:3, :3]) - 1.0) / 2.0
    return dp, float(np.arccos(np.clip(c, -1.0, 1.0)))


def point_displacement(X_a: np.ndarray, X_b: np.ndarray, points_C: np.ndarray) -> float:
    """rms of |X_b p − X_a p| over points p in the camera frame (m): how far a change of the
    extrinsics from X_a to X_b moves what the camera sees."""
    if len(points_C) == 0:
        return 0.0
    d = transform_points(X_b, points_C) - transform_points(X_a, points_C)
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))
