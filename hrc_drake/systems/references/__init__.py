"""References of the levels and of the scene: the automatic cycle, the position latch, the
workpiece-stand trajectory."""
