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
level2:                   # guidance, §4.5 Eqs 35-39, §7.2 iv
  F_l0: 3.0               # N
  u2_plus: 0.2
  K_2: 0.075              # s
  W2_bar: 1.0             # not in 001
  switching: {name: sign}      # sign = pos on this one-side row
  force: guide            # guide (001) | guide_minus_treatment (not in 001: the handle's own wrench)
level3:                   # speed reduction, §4.6 Eq 40, §7.2 v
  K_3v: 0.01              # 1/s
  u3_plus: 1.1
  switching: {name: sign}
level4:                   # home configuration, §4.7 Eq 41, §7.2 vi
  K_4v: 4.5               # 1/s
  K_4p: 0.75              # 1/s^2
  q0_deg: [1.04, -36.41, -1.39, 95.24, 2.08, 30.19, 188.29]
robot:                    # the Sawyer's joint velocity loop (Table line 24); not in 001
  q0: [0.01815142422074103, -0.6354743806511354, -0.02426007660272118, 1.6622515795993993,
       0.03630284844148206, 0.5269149011770881, 3.286280448580123]   # rad = level4.q0_deg
  kp: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]          # velocity commands: no position gain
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
sv_threshold: 1.0e-06     # not in 001 ("a tolerance", §6)
