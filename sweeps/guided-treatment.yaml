# Robustness campaign of the guided cell (001_920554ab7f6b80e6.txt §7): `hrc-drake sweep
# guided-treatment --trials N`. Format: hrc_drake/sweep/spec.py. The first seconds of the
# guided treatment (the tool down onto the plate, the operator grabbing the handle and guiding)
# with a drawn operator, treatment force, plate stiffness, sensor errors and faults.
experiment: guided-treatment
description: the start of the guided treatment with a drawn operator, force reference, contact, sensor errors and faults
duration: 4.0
parameters:
  operator.speed_scale: {uniform: [0.5, 3.0]}       # peak hand speed 0.05-0.3 m/s
  operator.t_attach: {uniform: [1.0, 2.0]}          # s: when the hand grabs the handle
  hand.stiffness: {uniform: [200.0, 600.0]}         # N/m
  level1.F_z_ref: {uniform: [-15.0, -5.0]}          # N, the treatment force
  contact.face_modulus: {loguniform: [5.0e4, 2.0e5]}   # Pa, the tool face's compliance
  # Nano25 (001 §7.1): resolution 1/24 N and 1/762 N m; noise std and the bias left after taring
  treatment_sensor.noise_std: {uniform: [[0, 0, 0, 0, 0, 0], [0.05, 0.05, 0.05, 0.002, 0.002, 0.002]]}
  treatment_sensor.bias: {uniform: [[-0.1, -0.1, -0.1, -0.005, -0.005, -0.005], [0.1, 0.1, 0.1, 0.005, 0.005, 0.005]]}
  guide_sensor.noise_std: {uniform: [[0, 0, 0, 0, 0, 0], [0.05, 0.05, 0.05, 0.002, 0.002, 0.002]]}
  guide_sensor.bias: {uniform: [[-0.1, -0.1, -0.1, -0.005, -0.005, -0.005], [0.1, 0.1, 0.1, 0.005, 0.005, 0.005]]}
faults:
  treatment_nan: {probability: 0.15, start: [1.8, 2.6], length: [0.2, 0.6]}
  treatment_frozen: {probability: 0.15, start: [1.8, 2.6], length: [0.2, 0.6]}
  guide_nan: {probability: 0.15, start: [1.8, 2.6], length: [0.2, 0.6]}
  guide_frozen: {probability: 0.15, start: [1.8, 2.6], length: [0.2, 0.6]}
invariants:
  - contact_true                # the true contact force > 0 after the first contact (a NaN reading is no loss of contact)
  - check:force_within_band     # 001 Eq 24's band
  - check:level2_active_only_if_phi2_positive
  - check:level2_inactive_without_operator
  - check:home_bounded
  - commands_finite
  - fault_detected
  - fault_stopped
  - fault_resumed
figure: [operator.speed_scale, level1.F_z_ref]
