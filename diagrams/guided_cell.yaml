# Guided-treatment cell of 001_920554ab7f6b80e6.txt (Sawyer + guide sensor + T handle + treatment
# sensor + tool, a plate on a table). Loaded into hrc_drake.cells.guided.config.GuidedCellConfig with
# yaml_load_typed. Controller values: 001 §7.2; "not in 001" marks this project's choices.
T_s: 0.02                 # s, §7.2 ii
plant_dt: 0.001           # s, not in 001
level1:                   # treatment force and orthogonality, §4.4 Eqs 29-34, §7.2 iii
  F_z_ref: -10.0          # N, a push (hrc_drake/levels/treatment_force.py)
  u1_plus: 0.06
  W1_bar: [0.75, 12.0, 12.0]   # z, alpha, beta
  K_1: [0.15, 0.15, 0.15]      # s
  switching: {name: sign}      # §7.4: sign | sat | tanh | quasi_continuous | super_twisting | twisting
  phi_scale: [1.0, 1.0, 1.0]   # the switching reads phi1 / phi_scale (N, N m, N m); sign unaffected
  F_xy_max: 0.0           # N, §7.4's one-side row sqrt(F_x^2 + F_y^2) - F_xy_max <= 0 (0: off)
  W1_xy_bar: 0.1          # its weight; not in 001
  derivative_ticks: 2     # F_dot over 2 ticks, (F - F_prev2)/(2 T_s); 1 = Table line 4 (hrc_drake/levels/force_derivative.py; not in 001)
  compensate_bias: true   # the force row with the tool point's J_dot q_dot (000 Eq 3; not in 001); false = Eq 33
level2:                   # guidance, §4.5 Eqs 35-39, §7.2 iv
  F_l0: 3.0               # N
  u2_plus: 0.2
  K_2: 0.075              # s
  W2_bar: 1.0             # not in 001
  switching: {name: sign}      # sign = pos on this one-side row
  force: guide            # guide (001) | guide_minus_treatment (not in 001: the handle's own wrench)
  derivative_ticks: 2     # as level1's; 1 = Table line 5
level3:                   # speed reduction, §4.6 Eq 40, §7.2 v
  K_3v: 0.01              # 1/s
  u3_plus: 1.1
  switching: {name: sign}
level4:                   # home configuration, §4.7 Eq 41, §7.2 vi
  K_4v: 4.5               # 1/s
  K_4p: 0.75              # 1/s^2
  q0_deg: [1.04, -36.41, -1.39, 95.24, 2.08, 30.19, 188.29]
robot:                    # the Sawyer's PI joint velocity loop (Table line 24); not in 001
  q0: [0.01815142422074103, -0.6354743806511354, -0.02426007660272118, 1.6622515795993993,
       0.03630284844148206, 0.5269149011770881, 3.286280448580123]   # rad = level4.q0_deg
  kp: [25133.0, 25133.0, 12566.0, 12566.0, 3142.0, 3142.0, 1257.0]   # N m/rad, integral gain of the PI velocity loop = 2 pi 10 Hz kd
  kd: [400.0, 400.0, 200.0, 200.0, 50.0, 50.0, 20.0]   # N m s/rad
  qdd_max: 50.0           # rad/s^2
  hold_decel: 5.0         # rad/s^2
  R_WN_rpy: [3.141592653589793, 0.0, 0.0]
guide_sensor:             # Nano25, 73 Hz low-pass (§7.2 i); 1 kHz sampling, no compensation: not in 001
  sensor_period: 0.001
  cutoff_hz: 73.0
  compensate_inertia: false
  compensate_weight: false
treatment_sensor:
  sensor_period: 0.001
  cutoff_hz: 73.0
  compensate_inertia: false
  compensate_weight: false
hand:                     # the operator's hand on the grip (the sanding cell's model); not in 001
  stiffness: 300.0        # N/m
  damping: 20.0           # N s/m
  max_force: 50.0         # N
  max_torque: 5.0         # N m
  release_time: 0.15      # s
  period: 0.01            # s
contact:                  # the tool-plate contact; not in 001
  face_modulus: 1.0e+5    # Pa, hydroelastic modulus of the tool face (K_face,z = 2.9e4 N/m)
  head_stiffness: 3300.0  # N/m, the compliant head carrying the tool: K_t,s,z = 2.97e3 N/m (Eq 34)
plate:                    # held above the table from lift_time (< 0: never); not in 001
  lift_time: -1.0         # s
  lift_duration: 4.0      # s, minimum-jerk move to held_q
  held_q: [0.0, 0.0, 0.06, 0.0, 0.06981317007977318, 0.17453292519943295]   # x y z yaw pitch roll (m, rad)
  held_kp: [1500.0, 1500.0, 1500.0, 20.0, 20.0, 20.0]   # N/m, N m/rad: hands holding the plate
  held_kd: [40.0, 40.0, 40.0, 0.1, 0.1, 0.1]            # N s/m, N m s/rad
operator:                 # the scripted hand of the experiments; not in 001
  t_attach: 2.0           # s, the hand grabs the handle (plate on the table)
  speed_scale: 1.0        # peak hand speed = speed_scale x 0.1 m/s
  regrab_delay: 1.5       # s after the plate is held, the hand grabs again
  table_strokes: [[0.05, 0.0], [0.05, 0.02], [-0.05, 0.02], [-0.05, -0.015], [0.05, -0.015], [0.0, 0.0]]   # m, W xy from the grab point
  held_strokes: [[0.04, 0.0], [0.04, 0.015], [-0.04, 0.015], [-0.04, -0.01], [0.0, 0.0]]
faults:                   # scripted sensor faults (kind none | nan | frozen) and the stale guard; not in 001
  treatment_sensor: {kind: none, t_start: 0.0, t_end: -1.0}
  guide_sensor: {kind: none, t_start: 0.0, t_end: -1.0}
  stale_repeats: 1        # ticks of bit-identical readings before a sensor counts as lost
path:                     # §7.4: Levels 2, 3 replaced by tracking a circle (when enabled); not in 001
  enabled: false
  radius: 0.025           # m
  period: 6.0             # s
  t_start: 1.5            # s
  ramp: 1.0               # s, angular rate ramp
  kp: 25.0                # 1/s^2
  kd: 10.0                # 1/s
  bump_height: 0.0        # m, the obstacle on the path (0: none)
  bump_radius: 0.02       # m, sphere radius of the spherical-cap bump
  bump_angle: 3.141592653589793   # rad, where on the circle
sv_threshold: 1.0e-06     # not in 001 ("a tolerance", §6)
