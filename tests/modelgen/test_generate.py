"""Generation of the robot models (hrc_drake/modelgen/generate.py): the committed models/ equal a fresh
generation, which is deterministic; a change is detected."""

from __future__ import annotations

from hrc_drake.modelgen import kr6
from hrc_drake.modelgen.generate import DEFAULT_MODELS_DIR, check_all, generated_files, write_all


def test_committed_models_equal_fresh_generation():
    assert check_all(DEFAULT_MODELS_DIR) == [], "run `python -m hrc_drake.modelgen`"


def test_generation_is_deterministic_and_check_detects_changes(tmp_path):
    assert generated_files() == generated_files()
    write_all(tmp_path)
    assert check_all(tmp_path) == []
    urdf = tmp_path / kr6.FILE
    urdf.write_text(urdf.read_text().replace('effort="300"', 'effort="301"'))
    assert check_all(tmp_path) == [kr6.FILE]
