"""Generator of the robot models in ``models/`` from the vendored robot data.

``python -m hrc_drake.modelgen`` regenerates the URDF files and ``models/package.xml``;
``--check`` exits 1 if the committed files differ from a fresh generation. See ``generate.py``
and, per robot, ``kr6.py``, ``iiwa.py``, ``sawyer.py`` (what comes from the data and what is
chosen, and why).
"""
