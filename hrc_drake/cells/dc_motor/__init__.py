"""dc_motor."""
