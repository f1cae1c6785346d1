"""Figures of the sanding experiments (hrc_drake/cells/sanding/figures.py) from synthetic signals
(tests/cells/sanding/conftest.py)."""

from __future__ import annotations

from hrc_drake.cells.sanding.figures import approach_figures, boundary_figures, manual_auto_figures


def test_figures_are_written(tmp_path, manual_auto, make_approach, make_boundary):
    s, cfg = make_approach()
    paths = approach_figures(s, cfg, tmp_path / "a")
    s, cfg = make_boundary()
    paths += boundary_figures(s, cfg, tmp_path / "b", relocation_time=20.0)
    s, cfg = manual_auto
    paths += manual_auto_figures(s, cfg, tmp_path / "c", relocation_time=25.0)
    names = [p.name for p in paths]
    assert names == ["fig5a_approach.png", "fig5b_approach_phase.png", "fig6_orientation.png",
                     "fig7_trajectory.png", "fig8_control.png", "fig10_boundary.png",
                     "fig11_orientation.png", "fig12_guidance.png", "fig13_trajectory.png",
                     "fig14_control.png", "fig15_timeline.png", "fig15_trajectory.png"]
    for p in paths:
        assert p.exists() and p.stat().st_size > 10_000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
