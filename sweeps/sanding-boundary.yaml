# The camera calibration of the sanding cell over mounting errors (000_a0458bdf489b65e5.txt §5.1:
# the workpiece within "around 1mm"): `hrc-drake sweep sanding-boundary --trials N`. Format:
# hrc_drake/sweep/spec.py. Every trial mounts the cameras with drawn extrinsic errors (0.1-0.3 deg
# and 2-5 mm per axis, a seed; `--set` fixes a corner, e.g. --set
# vision.cameras.calibration_error.rotation_std_deg=0.3 --set
# vision.cameras.calibration_error.position_std=0.005), calibrates them with the robot before the
# run (the default) and runs the boundary experiment with its door relocation (63-68 s); the
# estimate the controller used must stay within 1 mm and 0.5 deg over the whole run, and every
# camera's calibrated pose within 1 mm at the door at the start.
experiment: sanding-boundary
description: drawn camera mounting errors, calibration with the robot, the boundary experiment with its relocation
duration: 90.0                 # s per trial: the whole experiment, the relocation included
set:
  - vision.cameras.pipeline=inline      # one process per trial: the Dask workers are the parallelism
parameters:
  vision.cameras.calibration_error.rotation_std_deg: {uniform: [0.1, 0.3]}   # deg per axis
  vision.cameras.calibration_error.position_std: {uniform: [0.002, 0.005]}   # m per axis
  vision.cameras.calibration_error.seed: {integer: [0, 1000000]}
  vision.cameras.noise.seed: {integer: [0, 1000000]}
invariants:
  - check:pose_estimate_error          # <= 1 mm (000 §5.1)
  - check:pose_estimate_rotation       # <= 0.5 deg
  - check:extrinsics_after_calibration # every camera within 1 mm at the door after the calibration
  - commands_finite
figure: [vision.cameras.calibration_error.rotation_std_deg, vision.cameras.calibration_error.position_std]
