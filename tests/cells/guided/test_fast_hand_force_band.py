"""The guided campaign's fast hand (sweeps/guided-treatment.yaml, seed 10: 2.9x the scripted hand
speed, F_z,ref = -13.5 N): with the force row's J̇ q̇ compensation (level1.compensate_bias, the
default, hrc_drake/levels/treatment_force.py) F_z stays within 001 Eq 24's band; with Eq 33 as
written (false) the J̇ q̇ term along the tool axis, +0.06-0.12 m/s² at 0.2-0.3 m/s, takes it out."""

from __future__ import annotations

from hrc_drake.sweep.trial import run_trial

#: s: the trial up to just past its fastest stroke (the band was left at 3.2 s)
DURATION = 3.4


def test_a_fast_hand_keeps_the_force_in_the_band_only_with_the_bias_compensation(tmp_path):
    on = run_trial("guided-treatment", 10, duration=DURATION, out_root=tmp_path / "on", keep="none")
    off = run_trial("guided-treatment", 10, duration=DURATION, extra_set=["level1.compensate_bias=false"],
                    out_root=tmp_path / "off", keep="none")
    assert on["status"] == off["status"] == "ok", (on.get("error"), off.get("error"))
    assert on["check:force_within_band:pass"], on["check:force_within_band"]
    assert not off["check:force_within_band:pass"], off["check:force_within_band"]
    assert on["contact_true:pass"] and on["commands_finite:pass"]
