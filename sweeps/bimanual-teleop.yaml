# Robustness campaign of the bimanual cell (003_add137451ab957de.txt §6): `hrc-drake sweep
# bimanual-teleop --trials N`. Format: hrc_drake/sweep/spec.py. Both arms teleoperated at a drawn
# speed (script_time_scale < 1: faster), with a drawn brushing force, brush and board
# compliance, treatment-sensor errors and faults.
experiment: bimanual-teleop
description: both arms teleoperated faster than the paper, with a drawn force, compliances, sensor errors and faults
duration: 4.0
parameters:
  script_time_scale: {uniform: [0.25, 0.6]}          # both scripts 1.7-4x faster
  str.level2.F_z_ref: {uniform: [10.0, 30.0]}        # N
  scene.brush_stiffness: {uniform: [1000.0, 4000.0]} # N/m
  scene.board_force_stiffness: {loguniform: [1.0e4, 4.0e4]}   # N/m, the board in the WR's grip
  # Axia80 (003 §6.1): noise std and the bias left after taring, N and N m
  str.sensor.noise_std: {uniform: [[0, 0, 0, 0, 0, 0], [0.1, 0.1, 0.1, 0.005, 0.005, 0.005]]}
  str.sensor.bias: {uniform: [[-0.2, -0.2, -0.2, -0.01, -0.01, -0.01], [0.2, 0.2, 0.2, 0.01, 0.01, 0.01]]}
faults:
  treatment_nan: {probability: 0.2, start: [1.5, 2.6], length: [0.2, 0.6]}
  treatment_frozen: {probability: 0.2, start: [1.5, 2.6], length: [0.2, 0.6]}
invariants:
  - check:wr_boundary_within_band
  - check:wr_alpha_within_limit
  - check:wr_beta_within_limit
  - check:wr_gamma_within_limit
  - check:str_boundary_within_band
  - check:str_tool_on_board
  - contact_true                # the true contact force > 0 after the first contact (a NaN reading is no loss of contact)
  - commands_finite
  - fault_detected
  - fault_stopped
  - fault_resumed
figure: [script_time_scale, str.level2.F_z_ref]
