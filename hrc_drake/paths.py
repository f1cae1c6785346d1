"""Locations of the project's data folders (models, diagrams), independent of the working directory."""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_DIR = PACKAGE_DIR.parent
MODELS_DIR = REPO_DIR / "models"
DIAGRAMS_DIR = REPO_DIR / "diagrams"
DOCS_DIR = REPO_DIR / "docs"


def diagram_config(cell: str) -> Path:
    """The parameter YAML of a cell, e.g. diagram_config("dc_motor") -> diagrams/dc_motor.yaml."""
    return DIAGRAMS_DIR / f"{cell}.yaml"
