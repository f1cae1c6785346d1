# Bimanual cell of 003_add137451ab957de.txt (WR: KUKA LBR iiwa 14 R820 holding the methacrylate board;
# STR: KUKA KR6 R900 sixx + Axia80 + Ø140 mm brush). Loaded into
# hrc_drake.cells.bimanual.config.BimanualCellConfig with yaml_load_typed. Controller values: 003 §6.2;
# "not in 003" marks this project's choices.
plant_dt: 0.001           # s, not in 003
wr:
  T_w: 0.005              # s, 200 Hz (§6.2)
  level1:                 # boundary, §4.5.1 Eqs 30-35
    K_w1: 1.0             # s
    u_w1_plus: 4.0
    W: 0.06               # m
    H: 0.06
    M: 0.06
    m: 4.0
    activation: predictive   # paper = Eq 35 as written (hrc_drake/control/one_side.py)
  level2:                 # orientation limits, §4.5.2 Eqs 36-42
    K_w2: [0.5, 0.5, 2.0] # s
    W_w2: [1.0, 1.0, 1.0]
    u_w2_plus: 1.0
    angle_max_deg: [15.0, 15.0, 15.0]
    activation: predictive
  level3:                 # teleoperation, §4.5.3 Eq 43
    K_w3v: 1.5            # 1/s
    K_w3p: 1.0            # 1/s^2
    u_w3_plus: 0.001
    max_ref_speed: 0.5    # m/s, reference limiter; not in 003
    max_ref_rate: 1.0     # rad/s; not in 003
  level4:                 # home configuration, §4.5.4 Eq 44 (q_w0 = the start configuration)
    K_w4v: 0.8            # 1/s
    K_w4p: 0.5            # 1/s^2
  arm:                    # position servo; not in 003
    q0: [-0.76, 1.39, -1.56, 1.55, -1.39, 1.55, -0.79]   # rad, IK guess (the start pose is solved)
    start_tool_position_W: []
    kp: [2.0e+4, 2.0e+4, 1.0e+4, 1.0e+4, 5.0e+3, 3.0e+3, 2.0e+3]   # N m/rad
    kd: [4.0e+2, 4.0e+2, 2.0e+2, 2.0e+2, 60.0, 40.0, 20.0]          # N m s/rad
    qdd_max: 50.0
    hold_decel: 5.0
    R_WN_rpy: [0.0, 0.0, 0.0]     # unused: the WR's R_WN is the board's start orientation
str:
  T_s: 0.013333333333333334   # s, 75 Hz (§6.2)
  level1:                 # board boundary, §4.6.1 Eqs 45-50
    K_s1: 0.6             # s
    u_s1_plus: 6.0
    W: 0.07               # m
    H: 0.12
    m: 4.0
    activation: predictive
  level2:                 # force and torques, §4.6.2 Eqs 51-57
    F_z_ref: 20.0         # N, a push (the wrench the brush exerts, tool z into the board)
    K_s2: [1.5, 2.0, 2.0] # s
    W_s2_bar: [0.4, 0.6, 0.6]
    u_s2_plus: 1.0
    switching: {name: sign}   # 001 §7.4: sign | sat | tanh | quasi_continuous | super_twisting | twisting
    phi_scale: [1.0, 1.0, 1.0]   # the switching reads phi_s2 / phi_scale (N, N m, N m); sign unaffected
    derivative_ticks: 1   # F_dot over 1 tick (Table 2 line 8); 2 = (F - F_prev2)/(2 T_s) (hrc_drake/levels/force_derivative.py; not in 003)
  level3:                 # board-frame teleoperation, §4.6.3 Eqs 58-61
    K_s3v: 1.8            # 1/s
    K_s3p: 1.3            # 1/s^2
    u_s3_plus: 0.01
    max_ref_speed: 0.3    # m/s, reference limiter; not in 003
  arm:                    # position servo (the sanding cell's KR6 gains); not in 003
    q0: [0.0, -1.16, 1.43, 0.0, 1.31, 3.14]   # rad, IK guess (the start pose is solved)
    start_tool_position_W: []
    kp: [2.0e+5, 2.0e+5, 1.0e+5, 2.0e+4, 2.0e+4, 1.0e+4]
    kd: [1.4e+3, 1.9e+3, 5.7e+2, 42.0, 30.0, 4.2]
    qdd_max: 50.0
    hold_decel: 5.0
    R_WN_rpy: [3.141592653589793, 0.0, 0.0]
  sensor:                 # Axia80; not in 003
    sensor_period: 0.001
    cutoff_hz: 50.0
    noise_std: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    compensate_inertia: true
    compensate_weight: true
  start_gap: 0.002        # m, the brush starts above the board; not in 003
scene:                    # not in 003 (hrc_drake/cells/bimanual/scene.py)
  board_center_W: [0.62, 0.0, 0.60]
  board_yaw: 0.0
  wr_base_xyz_yaw: [1.2, 0.0, 0.0, 3.141592653589793]
  brush_stiffness: 2000.0         # N/m, the bristles
  board_force_stiffness: 2.0e+4   # N/m, board bushing
  board_torque_stiffness: [150.0, 150.0, 300.0]   # N m/rad
faults:
  treatment_sensor: {kind: none, t_start: 0.0, t_end: -1.0}
  stale_repeats: 1
sv_threshold: 1.0e-06
script_time_scale: 1.0       # both teleoperation scripts on the clock t / script_time_scale (shortened runs)
