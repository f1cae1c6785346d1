# Sanding cell of 000_a0458bdf489b65e5.txt (KR6 + guidance F/T sensor + sander + car-door panel).
# Loaded into hrc_drake.cells.sanding.config.SandingCellConfig with yaml_load_typed.
# Controller values: 000 §5.2. Everything marked "not in 000" is a choice of this project
# (reasons in hrc_drake/cells/sanding/config.py).
T_s: 0.01                 # s, §5.2 i)
plant_dt: 0.002           # s, not in 000 (MultibodyPlant discrete step, SAP; why: sanding_config.py)
level1:                   # §3.2, Eqs 10-18; §5.2 ii)
  eps_d: 0.002            # m
  K_d1: 2.5               # s
  K_b1: 1.6               # s
  u1_plus: 0.65
  m: 4.0
  W: 0.2                  # m, semi-axis along O x
  H: 0.25                 # m, semi-axis along O y
  M: 0.35                 # m, semi-axis along O z
  center: [-0.15, -0.12, 0.05]   # m in O, not in 000
  activation: predictive  # one-side rows: predictive (one step ahead, not in 000) | paper (000 Eq 17)
  switching: {name: sign} # 001 §7.4, not in 000: sign (= pos of Eq 17) | sat | tanh | quasi_continuous | super_twisting | twisting
level2:                   # §3.3, Eq 19; §5.2 iii)
  K_p2: 1.5
  K_d2: 1.8
  u2_plus: 0.01
  switching: {name: sign} # 001 §7.4, not in 000: sign = Eq 19
level3:                   # §3.4, Eqs 20-23; §5.2 iv)  (M3 = 10 I, C3 = 70 I)
  M3: 10.0
  C3: 70.0
  F_th: 1.0
  u3m_plus: 0.01
  u3a_plus: 0.01
  K_p3: 2.0
  K_d3: 4.2
  switching: {name: sign} # 001 §7.4, not in 000: sign = Eqs 22-23
automatic:                # §3.4.2; no values in 000
  enabled: true
  points: [[-0.22, -0.02, -0.00616], [-0.08, -0.22, -0.03104]]   # m in O, on the skin
  normals: []             # empty = from the panel mesh
  approach_distance: 0.08 # m
  fast_speed: 0.10        # m/s
  slow_speed: 0.02        # m/s
  dwell_time: 5.0         # s
  reach_distance: 0.005   # m: stages 2-3 wait until the tool tip is this close to the point (0 = time based)
  reach_timeout: 10.0     # s: longest wait, then the dwell starts anyway
solver:
  sv_threshold: 1.0e-6    # not in 000
robot:                    # KR6 R900 sixx at the world origin; joint servo not in 000
  q0: [0.0, -1.1709, 1.5903, 0.0, 1.1513, 3.1416]
  start_tool_position_W: []
  kp: [2.0e5, 2.0e5, 1.0e5, 2.0e4, 2.0e4, 1.0e4]   # N m/rad
  kd: [1.4e3, 1.9e3, 5.7e2, 42.0, 30.0, 4.2]       # N m s/rad
  qdd_max: 50.0           # rad/s^2
  hold_decel: 5.0         # rad/s^2
  R_WN_rpy: [3.141592653589793, 0.0, 0.0]
guidance_sensor:          # hrc_drake/systems/sensors/force_torque_sensor.py; not in 000 (Axia80, footnote 4)
  sensor_period: 0.005   # s
  cutoff_hz: 30.0
  noise_std: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  compensate_inertia: true
workpiece:                # door panel on the PD-driven stand, not in 000
  stand_xyz_yaw: [0.75, 0.0, 0.0, 0.0]
  X_mount_O_xyz_rpy: [0.0, 0.0, 0.08, 0.0, 0.0, 0.0]
  stand_kp: [2.0e5, 2.0e5, 2.0e5, 2.0e4]
  stand_kd: [4.0e3, 4.0e3, 4.0e3, 4.0e2]
  proximity_normal: smooth
hand:                     # operator's hand, not in 000
  stiffness: 300.0        # N/m
  damping: 20.0           # N s/m
  max_force: 50.0         # N
  max_torque: 5.0         # N m
  release_time: 0.15      # s
  period: 0.01            # s
operator:                 # the experiments' scripted operator (hrc_drake/systems/operator/hand_model.py OperatorConfig)
  weight_mass: 0.175      # kg, §5.3 (weight placed on the tool, first experiment)
  weight_time: 2.3        # s, §5.3
  push_scale: 1.0         # not in 000: x the depth a push aims beyond a face (force = hand.stiffness x depth)
  speed_scale: 1.0        # not in 000: x the hand's speeds (waypoint times / speed_scale)
vision:                   # workpiece pose (hrc_drake/cells/sanding/camera_pose_source.py); not in 000 except the sensors
  mode: cameras           # 3 Kinect-like RGB-D cameras + ICP (000 §1.3.2, §2.1, §5.1); ground_truth = plant pose
  stale_stop_time: 0.2    # s without a usable estimate -> Level 1 holds (tool stops), resumes when usable
  pose_smoothing: 0.05    # s, two first-order filters before the controllers (0 = none; pose_smoother.py)
  cameras:                # hrc_drake/perception/vision_config.py; cell choices in sanding_config.sanding_cameras
    rate_hz: 30.0
    pipeline: process     # render + cloud + ICP in a worker process (second core); if it dies: stale, hold, restarted
    extrapolate: true     # latency compensation with the track's velocity
    ring:
      center: [0.75, 0.0, 0.25]
      radius: 1.4
      height: 1.1
      azimuths_deg: [0.0, 135.0, -135.0]
    depth_camera: {width: 256, height: 212, fx: 182.75, fy: 182.75, z_min: 0.5, z_max: 4.5, pixel_stride: 1}
    proxy_segments: 16
    workpiece_render_triangles: 3000
  operator_hand:          # the operator's hand and forearm as seen by the cameras
    enabled: true
faults:
  force_nan: []
  force_freeze: []
  cameras: []             # e.g. [{camera: cam0, t_start: 5.0, t_end: 8.0}] (camera: cam0 | cam1 | cam2 | all)
visualization:
  overlay_period: 0.05
  recording_fps: 20.0
