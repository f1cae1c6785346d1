# Robustness campaign of the DC-motor study (001_920554ab7f6b80e6.txt §5): `hrc-drake sweep
# dc-motor-smc --trials N`. Format: hrc_drake/sweep/spec.py. The motor's parameters off their
# nominal values by up to 20 % (the controller keeps the paper's gains), a drawn reference and
# initial speed.
experiment: dc-motor-smc
description: the paper's controllers on a motor 20 % off nominal, with a drawn reference and initial speed
duration: 2.0
parameters:
  motor.J_m: {uniform: [0.08, 0.12]}
  motor.b_m: {uniform: [0.08, 0.12]}
  motor.R_m: {uniform: [0.8, 1.2]}
  motor.L_m: {uniform: [0.4, 0.6]}
  motor.omega0: {uniform: [-0.05, 0.05]}
  reference.offset: {uniform: [0.0, 0.1]}
  reference.amplitude: {uniform: [0.05, 0.12]}
invariants:
  - check:conventional_reaching_time
  - check:conventional_error_in_band
  - check:one_side_reaching_time
  - check:one_side_error_bounded
  - check:signals_finite
figure: [motor.J_m, reference.amplitude]
