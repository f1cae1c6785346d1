"""The bimanual scene (003 §6.1): start configurations, the contact stiffness written down, the
collision pairs."""

import math

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from hrc_drake.cells.bimanual.cell import start_configurations
from hrc_drake.cells.bimanual.config import BimanualCellConfig
from hrc_drake.cells.bimanual.scene import (BOARD_SIZE, X_board_B, add_bimanual_scene,
                                            build_str_control_plant, build_wr_control_plant, contact_stiffness,
                                            face_stiffness)


def test_start_configurations_put_the_board_and_the_brush_in_place():
    cfg = BimanualCellConfig()
    q_w0, q_s0 = start_configurations(cfg)
    wp, wf = build_wr_control_plant(cfg.scene)
    ctx = wp.CreateDefaultContext()
    wp.SetPositions(ctx, q_w0)
    X_WB = wf.CalcPoseInWorld(ctx).multiply(X_board_B())
    assert np.allclose(X_WB.translation(), cfg.scene.board_center_W, atol=1e-4)
    assert X_WB.rotation().matrix()[2, 2] == pytest.approx(1.0, abs=1e-4)      # face up
    lo, hi = wp.GetPositionLowerLimits(), wp.GetPositionUpperLimits()
    assert np.all(q_w0 > lo + 0.1) and np.all(q_w0 < hi - 0.1)                  # away from the limits
    sp, tcp = build_str_control_plant()
    c = sp.CreateDefaultContext()
    sp.SetPositions(c, q_s0)
    X = tcp.CalcPoseInWorld(c)
    assert X.translation()[2] - X_WB.translation()[2] == pytest.approx(cfg.str.start_gap, abs=1e-4)
    assert X.rotation().matrix()[2, 2] == pytest.approx(-1.0, abs=1e-4)        # brush pointing down


def test_contact_stiffness_is_the_series_of_face_bristles_and_board():
    cfg = BimanualCellConfig()
    kz, ka = face_stiffness()
    assert kz == pytest.approx(2.0e4 * math.pi * 0.07**2 / 0.0123, rel=1e-9)
    centre, edge = contact_stiffness(cfg.scene), contact_stiffness(cfg.scene, r=0.12)
    assert centre[0] == pytest.approx(1.0 / (1 / kz + 1 / 2000.0 + 1 / 2.0e4), rel=1e-9)
    assert edge[0] < centre[0]                     # the board gives more near its edges (003 §6.3.2)
    assert centre[1] == pytest.approx(1.0 / (1 / ka + 1 / 150.0), rel=1e-9)


def test_only_the_brush_and_the_board_can_touch():
    builder = DiagramBuilder()
    plant, sg = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    add_bimanual_scene(plant, sg, BimanualCellConfig().scene)
    plant.Finalize()
    inspector = sg.model_inspector()
    pairs = inspector.GetCollisionCandidates()
    names = {tuple(sorted(plant.GetBodyFromFrameId(inspector.GetFrameId(g)).name() for g in p)) for p in pairs}
    assert names == {("board", "brush")}
    assert BOARD_SIZE[:2] == (0.28, 0.38)
