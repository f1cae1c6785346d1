"""Robots: vendored robot data (``data/``, ``robot_data.py``), the papers' DH tables as verified
mappings onto the canonical joint convention (``dh.py``, pure numpy) and loading of the generated
models into Drake (``loading.py``; imports pydrake, so it is not imported here)."""
