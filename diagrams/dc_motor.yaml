# DC-motor study of 001_920554ab7f6b80e6.txt §5 (Fig. 3): the paper's simulation conditions.
T_s: 0.001            # s
motor:                # Eqs. 42-43
  J_m: 0.1            # kg m^2
  b_m: 0.1            # N m s
  K_m_e: 0.01         # V s
  K_m_t: 0.01         # N m / A
  R_m: 1.0            # ohm
  L_m: 0.5            # H
  omega0: 0.0         # rad/s, not given by the paper (motor at rest)
  i0: 0.0             # A, not given by the paper
controller:           # Eqs. 44-47
  K_eq_m: 0.1         # s
  K_in_m: 0.1         # s
  e_max: 0.02         # rad/s
  u_plus: 30.0        # V
  one_side_form: two_constraints   # e <= e_max and -e <= e_max, each its own phi; paper = Eq. 45's |e| row (not in 001)
reference:            # omega_ref(t) = 0.05 + 0.1 sin(1.33 pi t) rad/s
  offset: 0.05
  amplitude: 0.1
  frequency_factor: 1.33
