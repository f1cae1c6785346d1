"""Global registration (no initial guess): FPFH features + RANSAC, refined by ICP.

000 §1.3.2: "no previous phase is required" to locate the workpiece: the pose is found from the
camera cloud and the known model alone. Used at start-up and whenever tracking is lost (all
cameras blocked, fitness too low). Method (Rusu et al., "Fast Point Feature Histograms", 2009;
open3d's `registration_ransac_based_on_feature_matching`): both clouds at `voxel`, FPFH
descriptors, RANSAC over 3-point feature correspondences with edge-length and distance checks,
then point-to-plane ICP with open3d against the model cloud (wide gate, since the RANSAC pose is
only voxel-accurate), then the grid ICP of hrc_drake.vision.icp for the final fit.

A rotation prior (`GlobalParams.prior_rotation_max_deg`, chosen; 000 has none): candidates whose
rotation is farther than that from a prior pose (the workpiece's nominal placement before any
estimate, the last estimate after a loss) are discarded, and the search goes on with more RANSAC
runs. The door panel seen from the cell's cameras has a near-symmetric fit turned by π about its
normal (277 mm off at the door's origin) that two RANSAC runs can agree on; a door standing on its
stand is not turned by π between two frames or from its set-up.

Scene normals (needed by FPFH) are estimated from the scene cloud and turned towards the
cameras: a surface point is seen only from the side its outward normal faces, so the sign that
makes the normal face the camera most squarely is kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_drake.vision.icp import IcpResult, IcpStage, icp
from hrc_drake.vision.workpiece_model import WorkpieceModel


@dataclass(frozen=True)
class GlobalParams:
    """RANSAC settings (chosen; 000 gives none).

    ransac_iterations / confidence: open3d RANSACConvergenceCriteria.
    distance_factor: RANSAC inlier distance = distance_factor · model voxel.
    edge_length: open3d CorrespondenceCheckerBasedOnEdgeLength similarity (0.9 = 10 %).
    trials: independent RANSAC runs (different seeds) at most.
    agree_translation / agree_rotation_deg: two refined trials agree when their poses differ by
        less than this; the search stops at the first agreeing pair and keeps its better member.
        (A single RANSAC run on the door panel lands on a wrong, "slid" pose in about 1 of 16
        seeds: the skin is nearly a surface of revolution, and sliding along it keeps most points
        on the surface. Wrong poses differ from run to run and have fewer inliers, so agreement
        of two runs, or else the most inliers, is the acceptance rule.)
    refine_stages: grid ICP stages after the open3d wide-gate ICP.
    prior_rotation_max_deg: candidates farther than this from the prior's rotation are
        discarded (module docstring; 180: no prior). max_runs_factor: with discarded candidates
        the search runs at most max_runs_factor · trials RANSAC runs.
    """

    ransac_iterations: int = 60000
    confidence: float = 0.999
    distance_factor: float = 1.5
    edge_length: float = 0.9
    trials: int = 4
    agree_translation: float = 0.01
    agree_rotation_deg: float = 2.0
    refine_stages: tuple[IcpStage, ...] = (IcpStage(0.03, 0.02, 10), IcpStage(0.015, 0.008, 15))
    prior_rotation_max_deg: float = 180.0
    max_runs_factor: int = 3


def oriented_scene_cloud(points_W: np.ndarray, voxel: float, cam_positions_W: np.ndarray):
    """open3d cloud of the scene at `voxel` with normals facing the cameras."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points_W, float)))
    pcd = pcd.voxel_down_sample(voxel)
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2.5 * voxel, max_nn=30))
    P = np.asarray(pcd.points)
    N = np.asarray(pcd.normals)
    best_pos = np.full(len(P), -np.inf)
    best_neg = np.full(len(P), -np.inf)
    for c in np.atleast_2d(cam_positions_W):
        v = c - P
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        cos = np.einsum("ij,ij->i", N, v)
        best_pos = np.maximum(best_pos, cos)
        best_neg = np.maximum(best_neg, -cos)
    N[best_neg > best_pos] *= -1.0
    pcd.normals = o3d.utility.Vector3dVector(N)
    return pcd


def global_register(model: WorkpieceModel, points_W: np.ndarray, cam_positions_W: np.ndarray,
                    params: GlobalParams = GlobalParams(), seed: int = 0,
                    prior_X_WO: np.ndarray | None = None) -> IcpResult | None:
    """Best refined registration T_OW found without an initial guess, or None (too few points,
    or every candidate discarded by the rotation prior about `prior_X_WO` (4×4), module
    docstring)."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    voxel = model.params.global_voxel
    if len(points_W) < 20:
        return None
    scene = oriented_scene_cloud(points_W, voxel, cam_positions_W)
    if len(scene.points) < 20:
        return None
    feat = reg.compute_fpfh_feature(scene, o3d.geometry.KDTreeSearchParamHybrid(radius=5.0 * voxel, max_nn=100))
    dist = params.distance_factor * voxel
    results: list[IcpResult] = []
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        for run in range(params.trials * max(1, params.max_runs_factor)):
            if len(results) >= params.trials:
                break
            res = _trial(model, scene, feat, points_W, dist, voxel, params, int(seed) * 1000 + run)
            if not within_prior(res.T_OW, prior_X_WO, params.prior_rotation_max_deg):
                continue
            for other in results:
                if _agree(res.T_OW, other.T_OW, model.centroid, params):
                    return max((res, other), key=_score)
            results.append(res)
    return max(results, key=_score) if results else None


def rotation_angle_deg(R: np.ndarray) -> float:
    """Angle (deg) of a rotation matrix."""
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))))


def within_prior(T_OW: np.ndarray, prior_X_WO: np.ndarray | None, max_deg: float) -> bool:
    """The registration T_OW (world -> O) is turned at most max_deg from the prior X_WO (always
    true without a prior or with max_deg >= 180)."""
    if prior_X_WO is None or max_deg >= 180.0:
        return True
    R_cand = np.linalg.inv(T_OW)[:3, :3]
    return rotation_angle_deg(R_cand @ np.asarray(prior_X_WO, float)[:3, :3].T) <= max_deg


def _agree(T1: np.ndarray, T2: np.ndarray, g_O: np.ndarray, params: GlobalParams) -> bool:
    """Two registrations (world -> O) agree: rotation difference and the distance between the
    world positions they give the model centroid g_O are below the thresholds."""
    X1, X2 = np.linalg.inv(T1), np.linalg.inv(T2)
    ang = rotation_angle_deg(X1[:3, :3] @ X2[:3, :3].T)
    d = np.linalg.norm((X1[:3, :3] @ g_O + X1[:3, 3]) - (X2[:3, :3] @ g_O + X2[:3, 3]))
    return bool(ang < params.agree_rotation_deg and d < params.agree_translation)


def _trial(model: WorkpieceModel, scene, feat, points_W: np.ndarray, dist: float, voxel: float,
           params: GlobalParams, seed: int) -> IcpResult:
    """One RANSAC run (seeded) + open3d wide-gate point-to-plane ICP + grid ICP."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    o3d.utility.random.seed(seed)
    ransac = reg.registration_ransac_based_on_feature_matching(
        scene, model.cloud_global, feat, model.fpfh_global, True, dist,
        reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(params.edge_length),
         reg.CorrespondenceCheckerBasedOnDistance(dist)],
        reg.RANSACConvergenceCriteria(params.ransac_iterations, params.confidence))
    T = np.asarray(ransac.transformation)
    # Wide-gate refinement with open3d (k-d tree over the model cloud; the RANSAC pose is only
    # voxel-accurate, beyond the grid's margin), then the grid ICP for the final fit.
    for gate in (3.0 * voxel, 1.5 * voxel):
        r = reg.registration_icp(scene, model.cloud, gate, T,
                                 reg.TransformationEstimationPointToPlane(reg.TukeyLoss(0.5 * gate)),
                                 reg.ICPConvergenceCriteria(1e-7, 1e-7, 30))
        T = np.asarray(r.transformation)
    return icp(model, points_W, T, params.refine_stages)


def _score(res: IcpResult) -> float:
    """Ranking of candidate registrations: inlier count weighted by fitness."""
    return res.num_inliers * res.fitness
