# Robustness campaign of the sanding cell (000_a0458bdf489b65e5.txt §3.2): `hrc-drake sweep
# sanding-random-push --trials N`. Format: hrc_drake/sweep/spec.py. Every trial draws one push of
# a person (direction, how hard, how fast, how close to a face it starts), a weight on the tool,
# a relocation of the door, F/T noise and bias, camera noise and calibration error, and faults.
experiment: sanding-random-push
description: one drawn push against Level 1's constraints, with a weight, a relocation, sensor errors and faults
duration: 6.0                  # s per trial
set:
  # one process per trial: the Dask workers are the parallelism (the vision worker process of
  # pipeline = process would put two processes on each core)
  - vision.cameras.pipeline=inline
parameters:
  scenario.anchor_O: {uniform: [-0.28, -0.02]}          # m in O (x and y), on the skin under the region
  scenario.anchor_height: {uniform: [0.03, 0.25]}        # m above the skin
  scenario.push_azimuth_deg: {uniform: [-180.0, 180.0]}  # where the push goes
  scenario.push_elevation_deg: {uniform: [-90.0, 90.0]}  # -90: straight down onto the door
  scenario.face_gap: {uniform: [0.005, 0.04]}            # m inside the face at the start
  scenario.push_force: {uniform: [2.0, 40.0]}            # N, how hard (hand.max_force = 50 N)
  scenario.hand_speed: {uniform: [0.05, 0.5]}            # m/s, peak hand speed
  scenario.push_time: {uniform: [0.3, 0.8]}              # s
  scenario.push_hold: {uniform: [1.0, 2.5]}              # s
  operator.weight_mass: {uniform: [0.0, 2.0]}            # kg on the tool
  operator.weight_time: {uniform: [0.2, 3.0]}            # s
  scenario.relocation: {uniform: [-0.05, 0.05]}          # stand dx, dy, dz (m), dyaw (rad)
  scenario.relocation_start: {uniform: [0.5, 3.0]}       # s
  scenario.relocation_duration: {uniform: [1.0, 4.0]}    # s (up to 0.07 m/s)
  # Axia80 (000 §5.1): noise std and the bias left after taring, N and N m (below F_th = 1 N)
  guidance_sensor.noise_std: {uniform: [[0, 0, 0, 0, 0, 0], [0.2, 0.2, 0.2, 0.01, 0.01, 0.01]]}
  guidance_sensor.bias: {uniform: [[-0.3, -0.3, -0.3, -0.02, -0.02, -0.02], [0.3, 0.3, 0.3, 0.02, 0.02, 0.02]]}
  vision.cameras.noise.sigma_0: {uniform: [0.0005, 0.003]}          # m, depth noise at z_0
  vision.cameras.noise.seed: {integer: [0, 1000000]}
  vision.cameras.calibration_error.position_std: {uniform: [0.0, 0.001]}   # m
  vision.cameras.calibration_error.rotation_std_deg: {uniform: [0.0, 0.1]} # deg
  vision.cameras.calibration_error.seed: {integer: [0, 1000000]}
faults:                        # each drawn with its probability, window [start, start + length)
  guidance_nan: {probability: 0.15, start: [1.0, 3.0], length: [0.2, 1.5]}
  guidance_frozen: {probability: 0.15, start: [1.0, 3.0], length: [0.2, 1.5]}
  camera_blocked: {probability: 0.15, start: [1.0, 3.0], length: [0.2, 1.5]}
  cameras_lost: {probability: 0.15, start: [1.0, 3.0], length: [0.2, 1.5]}
invariants:
  - approach_distance          # the rigid tip never reaches the door (> 0 m)
  - check:free_outside_region  # at most 1 mm outside the region
  - check:free_sigma_max       # sigma_b <= T_s u1+
  - commands_finite
  - fault_detected
  - fault_stopped
  - fault_resumed
figure: [scenario.push_force, scenario.hand_speed]
