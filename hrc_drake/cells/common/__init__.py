"""Building blocks shared by the cells (e.g. the run-time, the scene from model directives)."""
