"""Robust point-to-plane ICP of a scene cloud against a `WorkpieceModel` (000 §2.1).

000 §2.1 obtains the workpiece pose with the Iterative Closest Point method (Besl & McKay) but
gives no variant. Chosen here: point-to-plane ICP (Chen & Medioni), Gauss-Newton on the pose with
iteratively reweighted Tukey biweights on the point-to-plane residuals (robust to points of the
robot, the hand or the stand next to the panel), correspondences from the model's closest-point
grid (one array lookup per point), coarse-to-fine in the correspondence gate and kernel width.

Direction: the scene points p_W are moved onto the model: T = X_OW (world -> workpiece frame O),
so every correspondence uses the exact triangle normal of the model (scene normals are never
estimated in the tracking loop). Residual r_i = n_i · (T p_i − c_i); with the increment
ξ = [ω, v] applied about the model centroid g (q' = g + Exp(ω)(q − g) + v), the Jacobian row is
J_i = [ (q_i − g) × n_i , n_i ] (rotation first).

The Gauss-Newton matrix H = Σ w_i J_i J_iᵀ at the solution is the information matrix of the
registration: `conditioning` normalises it (rotation scaled by the rms lever arm) so that its
eigenvalues show which motions the visible geometry constrains (a flat plate has three zero
eigenvalues: the two in-plane translations and the rotation about its normal).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hrc_drake.vision.workpiece_model import WorkpieceModel


@dataclass(frozen=True)
class IcpStage:
    """One coarse-to-fine stage: correspondence gate (|T p − c| ≤ gate, m), Tukey scale (m), iterations."""

    gate: float
    kernel: float
    iterations: int


TRACKING_STAGES: tuple[IcpStage, ...] = (IcpStage(0.03, 0.02, 3), IcpStage(0.015, 0.008, 8))


@dataclass
class IcpResult:
    """Outcome of `icp`.

    T_OW: 4×4 registration (world -> O); the workpiece pose is X_WO = T_OW⁻¹.
    fitness: inliers / scene points inside the model's grid box at the final pose.
    inlier_rmse: rms point-to-plane residual of the inliers (m).
    num_points: scene points given; num_near: inside the grid box; num_inliers.
    iterations: Gauss-Newton iterations run; converged: last increment below tolerance.
    hessian: 6×6 Σ w J Jᵀ at the final pose (rotation rows first, about the model centroid).
    lever: rms distance of the inliers from the model centroid (m), used to normalise rotations.
    """

    T_OW: np.ndarray
    fitness: float
    inlier_rmse: float
    num_points: int
    num_near: int
    num_inliers: int
    iterations: int
    converged: bool
    hessian: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))
    lever: float = 1.0


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector w (Rodrigues)."""
    th = float(np.linalg.norm(w))
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if th < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(th) / th * K + (1.0 - np.cos(th)) / th ** 2 * (K @ K)


def tukey_weights(r: np.ndarray, k: float) -> np.ndarray:
    """Tukey biweight w = (1 − (r/k)²)² for |r| < k, else 0."""
    u = r / k
    return np.where(np.abs(u) < 1.0, (1.0 - u * u) ** 2, 0.0)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a × b for (N, 3) arrays (faster than np.cross for this shape)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def icp(model: WorkpieceModel, points_W: np.ndarray, T_OW0: np.ndarray,
        stages: tuple[IcpStage, ...] = TRACKING_STAGES, tol: float = 1e-5,
        min_points: int = 30, coarse_points: int = 3000, fine_points: int = 0) -> IcpResult:
    """Point-to-plane ICP of `points_W` (N, 3) against `model`, starting from T_OW0 (4×4).

    Points that start farther than the largest gate outside the model's grid box cannot get a
    correspondence and are dropped first; stages before the last one use an evenly strided
    subset of at most `coarse_points` points, the last one at most `fine_points` (0: all; a cap
    of 6000 on the door panel saved ~1 ms and raised the worst error from 0.24 to 0.31 mm, so
    none by default); the evaluation uses all.

    The per-point work of each iteration and of the evaluation is one compiled pass
    (hrc_drake/vision/kernels.py); `icp_reference` is the same algorithm in numpy.
    """
    from hrc_drake.vision import kernels as K

    P_all = np.ascontiguousarray(points_W, dtype=float)
    T = np.array(T_OW0, float)
    g = np.ascontiguousarray(model.centroid, dtype=float)
    gk = _grid_args(model.grid)
    if len(P_all):
        margin = max(st.gate for st in stages) if stages else 0.0
        P_all = P_all[K.box_mask(P_all, np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]),
                                 model.grid.origin - margin, model.grid.upper + margin)]
    H = np.zeros((6, 6))
    b = np.zeros(6)

    def system(P, T, st):
        n_w = K.gauss_newton_system(P, np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]), *gk, g,
                                    st.gate * st.gate, st.kernel, H, b)
        return n_w, H, b

    T, iters, converged = _iterate_stages(system, P_all, T, g, stages, tol, min_points, coarse_points,
                                          fine_points, subset=np.ascontiguousarray)
    res = evaluate(model, P_all, T, stages[-1], iterations=iters, converged=converged)
    res.num_points = len(points_W)
    return res


def _iterate_stages(system, P_all: np.ndarray, T: np.ndarray, g: np.ndarray, stages: tuple[IcpStage, ...],
                    tol: float, min_points: int, coarse_points: int, fine_points: int,
                    subset=lambda P: P) -> tuple[np.ndarray, int, bool]:
    """The coarse-to-fine loop of `icp` and `icp_reference`: per stage the strided subset of
    P_all (passed through `subset`), per iteration ``system(P, T, stage)`` -> (points with a
    non-zero weight, H, b) and, with at least `min_points` of them, one Gauss-Newton update.
    Returns (T, iterations run, converged)."""
    iters = 0
    converged = False
    for i_st, st in enumerate(stages):
        last = i_st == len(stages) - 1
        cap = fine_points if last else coarse_points
        P = P_all if cap <= 0 or len(P_all) <= cap else subset(P_all[::int(np.ceil(len(P_all) / cap))])
        for _ in range(st.iterations):
            n_w, H, b = system(P, T, st)
            if n_w < min_points:
                break
            T, converged = _gauss_newton_update(T, H, b, g, tol)
            iters += 1
            if converged:
                break
    return T, iters, converged


def _gauss_newton_update(T: np.ndarray, H: np.ndarray, b: np.ndarray, g: np.ndarray,
                         tol: float) -> tuple[np.ndarray, bool]:
    """One damped Gauss-Newton step: ξ = (H + λI)⁻¹ b (λ = 1e-9 tr H + 1e-12) applied about the
    model centroid g (q' = g + Exp(ω)(q − g) + v) to T; returns (the new T, both parts of ξ
    below tol)."""
    lam = 1e-9 * np.trace(H) + 1e-12
    xi = np.linalg.solve(H + lam * np.eye(6), b)
    R = so3_exp(xi[:3])
    T_inc = np.eye(4)
    T_inc[:3, :3] = R
    T_inc[:3, 3] = g - R @ g + xi[3:]
    return T_inc @ T, bool(np.linalg.norm(xi[:3]) < tol and np.linalg.norm(xi[3:]) < tol)


def _grid_args(grid) -> tuple:
    """The closest-point grid's arrays in the order the kernels take them."""
    return (grid._origin_padded, 1.0 / grid.spacing, grid._max_ijk, grid._strides, grid._flat, grid._data)


def icp_reference(model: WorkpieceModel, points_W: np.ndarray, T_OW0: np.ndarray,
                  stages: tuple[IcpStage, ...] = TRACKING_STAGES, tol: float = 1e-5,
                  min_points: int = 30, coarse_points: int = 3000, fine_points: int = 0) -> IcpResult:
    """`icp` in numpy (the reference of the compiled version; ~8× slower on the door panel)."""
    P_all = np.asarray(points_W, float)
    T = np.array(T_OW0, float)
    g = model.centroid
    grid = model.grid
    P_all = P_all[_near_grid(model, P_all, T, max(st.gate for st in stages) if stages else 0.0)]

    def system(P, T, st):
        q = P @ T[:3, :3].T + T[:3, 3]
        c, n, ok = grid.lookup(q)
        d = q - c
        r = np.einsum("ij,ij->i", d, n)
        w = tukey_weights(r, st.kernel)
        w *= ok & (np.einsum("ij,ij->i", d, d) <= st.gate * st.gate)
        n_w = np.count_nonzero(w)
        if n_w < min_points:
            return n_w, None, None
        J = np.empty((len(q), 6))
        J[:, :3] = _cross(q - g, n)
        J[:, 3:] = n
        Jw = J * w[:, None]
        return n_w, Jw.T @ J, -(Jw.T @ r)

    T, iters, converged = _iterate_stages(system, P_all, T, g, stages, tol, min_points, coarse_points,
                                          fine_points)
    res = evaluate_reference(model, P_all, T, stages[-1], iterations=iters, converged=converged)
    res.num_points = len(points_W)
    return res


def icp_open3d(model: WorkpieceModel, points_W: np.ndarray, T_OW0: np.ndarray,
               stages: tuple[IcpStage, ...] = TRACKING_STAGES, tol: float = 1e-5) -> IcpResult:
    """The same registration with open3d's `registration_icp` (point-to-plane, TukeyLoss of each
    stage's kernel, the stage's gate as max correspondence distance and its iteration cap)
    against the model cloud (`model.cloud`, with normals); scored by `evaluate` like `icp`.

    open3d builds the k-d tree of the target inside every call (~12 ms for the 32 000-point door
    panel model), which is why `icp` (closest-point grid built once) is the default."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    P_all = np.asarray(points_W, float)
    T = np.array(T_OW0, float)
    P = P_all[_near_grid(model, P_all, T, max(st.gate for st in stages) if stages else 0.0)]
    src = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(P))
    iters = 0
    for st in stages:
        r = reg.registration_icp(src, model.cloud, st.gate, T,
                                 reg.TransformationEstimationPointToPlane(reg.TukeyLoss(st.kernel)),
                                 reg.ICPConvergenceCriteria(tol, tol, st.iterations))
        T = np.asarray(r.transformation)
        iters += st.iterations
    res = evaluate(model, P, T, stages[-1], iterations=iters, converged=True)
    res.num_points = len(points_W)
    return res


def register(method: str, model: WorkpieceModel, points_W: np.ndarray, T_OW0: np.ndarray,
             stages: tuple[IcpStage, ...] = TRACKING_STAGES, tol: float = 1e-5) -> IcpResult:
    """`icp` ("fast") or `icp_open3d` ("open3d")."""
    if method == "open3d":
        return icp_open3d(model, points_W, T_OW0, stages, tol)
    if method != "fast":
        raise ValueError(f"unknown ICP method {method!r} (fast, open3d)")
    return icp(model, points_W, T_OW0, stages, tol)


def _in_grid_box(model: WorkpieceModel, q_O: np.ndarray, margin: float) -> np.ndarray:
    """Mask of the points q_O (model frame) within `margin` of the model's closest-point grid box."""
    return np.all((q_O >= model.grid.origin - margin) & (q_O <= model.grid.upper + margin), axis=1)


def _near_grid(model: WorkpieceModel, P_W: np.ndarray, T_OW: np.ndarray, margin: float) -> np.ndarray:
    """Mask of the world points P_W that T_OW maps within `margin` of the grid box (farther ones
    cannot get a correspondence within that gate)."""
    return _in_grid_box(model, P_W @ T_OW[:3, :3].T + T_OW[:3, 3], margin)


def evaluate(model: WorkpieceModel, points_W: np.ndarray, T_OW: np.ndarray, stage: IcpStage,
             iterations: int = 0, converged: bool = False) -> IcpResult:
    """Fitness, inlier rmse and Gauss-Newton matrix of the registration T_OW (inlier: |r| < kernel, within gate)."""
    from hrc_drake.vision import kernels as K

    P = np.ascontiguousarray(points_W, dtype=float).reshape(-1, 3)
    T_OW = np.asarray(T_OW, float)
    g = np.ascontiguousarray(model.centroid, dtype=float)
    H = np.zeros((6, 6))
    n_near, n_in, sr2, sl2 = K.evaluate_registration(
        P, np.ascontiguousarray(T_OW[:3, :3]), np.ascontiguousarray(T_OW[:3, 3]), *_grid_args(model.grid), g,
        model.grid.origin, model.grid.upper, stage.gate ** 2, stage.kernel, H)
    return IcpResult(
        T_OW=T_OW, fitness=n_in / n_near if n_near else 0.0,
        inlier_rmse=float(np.sqrt(sr2 / n_in)) if n_in else float("inf"),
        num_points=len(P), num_near=int(n_near), num_inliers=int(n_in), iterations=iterations,
        converged=converged, hessian=H, lever=float(np.sqrt(sl2 / n_in)) if n_in else 1.0)


def evaluate_reference(model: WorkpieceModel, points_W: np.ndarray, T_OW: np.ndarray, stage: IcpStage,
             iterations: int = 0, converged: bool = False) -> IcpResult:
    """`evaluate` in numpy (the reference of the compiled version)."""
    P = np.asarray(points_W, float)
    q = P @ T_OW[:3, :3].T + T_OW[:3, 3]
    near = _in_grid_box(model, q, 0.0)
    c, n, ok = model.grid.lookup(q)
    d = q - c
    r = np.einsum("ij,ij->i", d, n)
    inl = ok & (np.einsum("ij,ij->i", d, d) <= stage.gate ** 2) & (np.abs(r) < stage.kernel)
    n_near = int(near.sum())
    n_in = int(inl.sum())
    g = model.centroid
    H = np.zeros((6, 6))
    lever = 1.0
    if n_in > 0:
        qs, ns = q[inl], n[inl]
        w = tukey_weights(r[inl], stage.kernel)
        J = np.hstack([_cross(qs - g, ns), ns])
        H = (J * w[:, None]).T @ J
        lever = float(np.sqrt(np.mean(np.sum((qs - g) ** 2, axis=1))))
    return IcpResult(
        T_OW=T_OW, fitness=n_in / n_near if n_near else 0.0,
        inlier_rmse=float(np.sqrt(np.mean(r[inl] ** 2))) if n_in else float("inf"),
        num_points=len(P), num_near=n_near, num_inliers=n_in, iterations=iterations,
        converged=converged, hessian=H, lever=lever)


@dataclass
class Conditioning:
    """Eigen-analysis of the normalised point-to-plane information matrix.

    eigenvalues: ascending, of Hn = S H S / Σw with S = diag(1/L, 1/L, 1/L, 1, 1, 1), L = lever
        (a dimensionless 6×6 whose trace is 1 for unit weights: each point contributes
        |[(q−g)×n / L, n]|² ≈ 1 on average).
    eigenvectors: columns, same order (rotation part first, in the scaled coordinates).
    condition: λ_max / λ_min.
    std_translation: predicted 1-σ translation error (m) along O's x, y, z from the residual
        rmse σ: sqrt(diag(σ² H⁻¹)) (independent noise; systematic errors are not included).
    std_rotation: same for the rotation vector (rad).
    """

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    condition: float
    std_translation: np.ndarray
    std_rotation: np.ndarray


def conditioning(res: IcpResult) -> Conditioning:
    """`Conditioning` of an ICP result (see the class docstring)."""
    H = res.hessian
    wsum = res.num_inliers if res.num_inliers else 1
    L = res.lever
    S = np.diag([1 / L, 1 / L, 1 / L, 1.0, 1.0, 1.0])
    # H is in (ω, v); in scaled rotation coordinates θ = L ω the matrix is S H S.
    Hn = S @ H @ S / wsum
    ev, V = np.linalg.eigh(0.5 * (Hn + Hn.T))
    cond = float(ev[-1] / ev[0]) if ev[0] > 0 else float("inf")
    sigma = res.inlier_rmse if np.isfinite(res.inlier_rmse) else 0.0
    try:
        cov = sigma ** 2 * np.linalg.inv(H)
        std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:
        std = np.full(6, np.inf)
    return Conditioning(eigenvalues=ev, eigenvectors=V, condition=cond,
                        std_translation=std[3:], std_rotation=std[:3])
