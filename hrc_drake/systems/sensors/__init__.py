"""Sensors: force/torque (with its config), surface proximity {d, n}, disc contact."""
