# Paper claims of each experiment, quoted verbatim from shared/seeds/<paper>.txt (whitespace normalised).
#
# Each quote is an exact substring of the paper's text after " ".join(text.split()). The check
# names are those the experiment's run reports in summary.json "checks" (its CHECKS functions plus
# the runner's signals_finite); a claim whose checks is [] is stated by the paper but not tested.
# not_claimed_by_paper lists the experiment's checks that no quoted claim covers.

# ---------------------------------------------------------------------------------------------
# 001_920554ab7f6b80e6.txt: SMC theory, DC motor (§5), guided cell (§7)

dc-motor-smc:
  paper: 001_920554ab7f6b80e6.txt
  claims:
    - quote: "Fig. 3 shows the simulation results for both conventional and one-side SMCs. It can be seen that, once the initial error has been corrected (reaching mode), the conventional SMC keeps the error signal at zero (top graph) switching the control action value from positive to negative and vice versa (second graph), which is known as SM."
      where: "§5, Fig. 3"
      checks: [conventional_reaching_time, conventional_phi_in_band, conventional_error_in_band, conventional_switching_share]
    # The sentence continues "(top graph) in order to keep the system within the limits." after the
    # Figure 3 caption, which the text extraction placed in the middle of it.
    - quote: "In contrast, the one-side SMC only applies a correction (third graph), i.e., the value of the control signal is not zero, when the error signal is about to leave the allowed region"
      where: "§5, Fig. 3"
      checks: [one_side_reaching_time, one_side_error_bounded, one_side_zero_voltage_share]
    - quote: "Therefore, it can be concluded that the proposed one-side SMC has a good performance and is especially suitable for non-negligible allowed regions, since otherwise the behavior is very similar to that obtained with conventional SMC."
      where: "§5, Fig. 3"
      checks: []
    - quote: "It is important to remark that when the one-side SMC applies no correction, the control signal can be used to achieve other goals of lower-priority tasks, see Section 2."
      where: "§5"
      checks: [one_side_zero_voltage_share]
  not_claimed_by_paper: [signals_finite]

guided-treatment:
  paper: 001_920554ab7f6b80e6.txt
  claims:
    - quote: 'In particular, it can be seen that the equality constraints $\{\sigma_{1,z}, \sigma_{1,\alpha}, \sigma_{1,\beta}\}$ are switching around zero as expected. This means that the surface treatment is being done properly: the tool orientation is perpendicular to the object surface and the pressure with the tool on the surface is being kept around the desired value regardless the changes of the object position, orientation and stiffness.'
      where: "§7.3, Fig. 6"
      checks: [contact_kept, force_within_band, force_rms, torque_alpha_rms, torque_beta_rms, tool_normal_to_plate]
    - quote: 'Note that the amplitude of the chattering band for the equality constraint $\phi_{1,z}$ is significantly reduced for the time interval 86s–164s in the graph (1m40s–2m58s in the video), which corresponds to the phase when the flat object is held above the table.'
      where: "§7.3, Fig. 6, Eqs. (24), (34)"
      checks: [held_chattering_smaller]
    - quote: "In particular, it can be seen how the constraint of Level 2 ϕ_2 is activated, see the fifth plot, when small force magnitudes are detected, see the fourth plot. Note that the main objective of Level 2 is to be very sensitive to the human operator’s forces in order to track its movements, which is successfully attained as shown in the video:"
      where: "§7.3, Fig. 6"
      checks: [level2_active_only_if_phi2_positive, level2_inactive_without_operator, guided_along_force]
    - quote: "Fig. 5c and 5d (interval 1m27s–1m30s in the video of the experiment) show how the robot tool smoothly stops when the user leaves the guiding handle¹; and Fig. 5e and 5f (interval 1m41s–1m49s in the video of the experiment) and Fig. 5g and 5h (interval 2m06s–2m14s in the video of the experiment) show how the user can guide the robot tool or leave it motionless, respectively, even when the flat object changes its position, orientation and stiffness, i.e., when the flat object is held above the table."
      where: "§7.3, Fig. 5"
      checks: [stop_after_release1, no_reversal_after_release1, stop_after_release2, no_reversal_after_release2]
    - quote: "Fig. 7 shows the trajectory followed by the robot tool, where it can be seen that a large area has been covered by the tool during the experiment: around 0.3 meters in both X - and Y -axes and 0.2 meters in Z -axis."
      where: "§7.3, Fig. 7"
      checks: [coverage_table, coverage_held]   # these compare the tool path with the scripted hand's strokes, not with 0.3 m / 0.2 m
    - quote: "the control commands computed in Level 4 are small compared to those computed at the higher levels. However, Level 4 commands cannot be neglected since they allow to avoid a bias self-motion for the redundant robot which may lead achieving a critical region, e.g., the joint limits."
      where: "§7.3, Fig. 8"
      checks: [level4_smallest, home_bounded, home_no_drift]
  not_claimed_by_paper: [signals_finite]

guided-chattering:
  paper: 001_920554ab7f6b80e6.txt
  claims:
    - quote: "The experiment consists in tracking a circular reference trajectory with the flat target resting on the table and a fixed obstacle at the mid point of the circle."
      where: "§7.4, Fig. 9"
      checks: [bump_crossed_sign, bump_crossed_super_twisting, bump_crossed_tanh, bump_crossed_quasi_continuous, bump_crossed_twisting]
    - quote: 'Moreover, the following inequality constraint is also included in Level 1 to adapt the tool position to the surface obstacles: $\sigma_{1,xy} = \sqrt{F_{t,x}^2 + F_{t,y}^2} - F_{xy,\max} \leq 0$, where $F_{xy,\max} = 15$ N is the maximum allowed value for the linear force measured by the treatment sensor in the tool XY plane. This inequality constraint is fulfilled using the proposed one-side SMC.'
      where: "§7.4"
      checks: [lateral_force_limited_sign, lateral_force_limited_super_twisting, lateral_force_limited_tanh, lateral_force_limited_quasi_continuous, lateral_force_limited_twisting]
    - quote: "The following options available in the literature have been tested to reduce the chattering effect of the proposed SMC: hyperbolic tangent function [7] as commutation function, quasi-continuous SMC [17] and twisting and super-twisting SMCs [16]. Among all of them, the best results have been obtained using the super-twisting SMC."
      where: "§7.4"
      checks: []   # all five switchings run, but no check ranks super-twisting above tanh, quasi-continuous and twisting
    - quote: "Fig. 9 shows a comparison experiment between the standard and the chattering-free SMCs. It can be seen in Fig. 9a that the tool trajectory is smoother for the chattering-free SMC, whereas Fig. 9b shows that the frequency harmonics of the chattering-free SMC are lower, particularly for the rotation α in the X -axis, i.e., in the direction of the obstacle."
      where: "§7.4, Fig. 9a, Fig. 9b"
      checks: [super_twisting_smoother_path, super_twisting_lower_hf_power_alpha]
  not_claimed_by_paper: [contact_kept_sign, force_within_band_sign, contact_kept_super_twisting, force_within_band_super_twisting, contact_kept_tanh, force_within_band_tanh, contact_kept_quasi_continuous, force_within_band_quasi_continuous, contact_kept_twisting, force_within_band_twisting, signals_finite]

# ---------------------------------------------------------------------------------------------
# 000_a0458bdf489b65e5.txt: sanding cell (§5.3)

sanding-approach:
  paper: 000_a0458bdf489b65e5.txt
  claims:
    - quote: 'Note that the reduction rate is roughly constant during the interval 2.3s-6.3s, see the middle graph of Fig. 5(a) This is because the tool guidance of the manual operation in Level 3 converts the small weight, which is constant, to a downward speed $v_{n,z}$ for the end-effector of the robotic arm'
      where: "§5.3, Fig. 5(a)"
      checks: [approach_admittance_follow]
    - quote: 'as shown in the bottom graph of Fig. 5(a) at about 6.3s the approach constraint becomes active. From then, the distance reduction rate and the negative vertical velocity $v_{n,z}$ of the end-effector of the robotic arm are progressively reduced due to the approach constraint in Level 1.'
      where: "§5.3, Fig. 5(a)"
      checks: [approach_rate_bound]   # the activation time (6.3 s) itself is not checked
    - quote: 'Finally, at about 22s the robot arm approximately reaches the security distance, i.e., $d = \epsilon_d$, and stops its movement.'
      where: "§5.3, Fig. 5(a)"
      checks: [approach_rest_distance, approach_at_rest, approach_distance_positive]   # the time (22 s) is not checked
    - quote: 'A graph relating the distance and the distance reduction rate is shown in Fig. 5(b), where it can be appreciated that the system has a switching behavior (as usual in SMC) around the boundary of the approach constraint, which is obtained from (10) as $\dot{d} = -(1/K_2)(d - \epsilon_d)$.'
      where: "§5.3, Fig. 5(b), Eq. (10)"
      checks: [approach_rate_bound]
    - quote: "In particular, the first and second graphs show that the values of roll and yaw angles are very similar to the reference values supplied by the machine vision system, which is due to the orientation control implemented in Level 2. Moreover, the yaw angle is approximately constant, see the bottom graph."
      where: "§5.3, Fig. 6"
      checks: [approach_tool_axis_on_normal, approach_no_spin]
    - quote: "The Cartesian position of the end-effector of the robotic arm in the first experiment is represented in Fig. 7, where it can be noted that the trajectory followed by the robot end-effector is approximately a vertical straight line of about 0.25m."
      where: "§5.3, Fig. 7"
      checks: []
    - quote: "The maximum workpiece position error given by the used 3D camera network was around 1mm, which was acceptable for the proposed application."
      where: "§5.1"
      checks: [pose_estimate_error]   # the estimate the controller used, after the calibration with the robot (hrc_drake/perception/camera_calibration.py)
  not_claimed_by_paper: [signals_finite, pose_estimate_rotation, extrinsics_after_calibration]

sanding-boundary:
  paper: 000_a0458bdf489b65e5.txt
  claims:
    - quote: 'Note that the constraint is activated during six intervals (see the bottom graph) but the tool position $\overline{\mathbf{p}}_w$ (relative to the workpiece) is properly confined within the allowed area since the value of σ_b is always less than zero, see the top graph and (13).'
      where: "§5.3, Fig. 10, Eq. (13)"
      checks: [boundary_active_intervals, boundary_sigma_max, boundary_outside_region]   # boundary_active_intervals asks for >= 3 intervals, not six
    - quote: "where it can be seen that the forces exerted by the human operator are properly followed by the tool velocities except at some intervals (see the second and third graphs) due to the activation of the boundary constraint, as shown in Fig. 10. That is, the tool does not follow the operator forces if that means leaving the allowed area."
      where: "§5.3, Fig. 12"
      checks: [boundary_blocks_outward_force]   # "properly followed" outside those intervals is not checked here
    - quote: "Note that, despite the tool guidance performed by the user, the trajectory followed by the robot tool is properly confined within the allowed area, whose boundary is given by a superellipse, which looks like a rectangular prism with rounded corners as shown in the figure."
      where: "§5.3, Fig. 13"
      checks: [boundary_sigma_max, boundary_outside_region]
    - quote: "In particular, as explained above, in the second experiment the workpiece (i.e., the car door) is arbitrarily relocated at around 1m09s and, subsequently, the boundary constraint is properly activated to prevent the tool from leaving the allowed area, which is properly updated after the workpiece relocation."
      where: "§5.3, Fig. 9(c), Fig. 9(d)"
      checks: [boundary_relocated, boundary_tracks_relocation, boundary_active_after_relocation]
    - quote: "As before, the first and second graphs show that the values of roll and yaw angles are very similar to the reference values supplied by the machine vision system, which is due to the orientation control implemented in Level 2. Moreover, the yaw angle is mainly modified at the beginning of the experiment,"
      where: "§5.3, Fig. 11"
      checks: []
    - quote: "Note that the commanded acceleration computed by Level 1 (see the top graph) is non-zero when the boundary constraint is active"
      where: "§5.3, Fig. 14"
      checks: []
    - quote: "The maximum workpiece position error given by the used 3D camera network was around 1mm, which was acceptable for the proposed application."
      where: "§5.1"
      checks: [pose_estimate_error]   # the estimate the controller used, after the calibration with the robot (hrc_drake/perception/camera_calibration.py)
  not_claimed_by_paper: [signals_finite, pose_estimate_rotation, extrinsics_after_calibration]

sanding-manual-auto:
  paper: 000_a0458bdf489b65e5.txt
  claims:
    - quote: "at around 43s, see Fig. 15(a)], the robotic arm is using the automatic operation to perform the sanding on a pre-established point of the workpiece surface (two pre-established points of the workpiece surface were cyclically used by the automatic operation);"
      where: "§5.3, Fig. 15(a)"
      checks: [auto_stage_order, auto_points_treated, auto_points_reached, pad_contact_in_dwell]
    - quote: "in the interval 1m03s–1m12s, see Fig. 15(b) and Fig. 15(c), the human operator uses the tool guidance to treat other regions of the workpiece surface; at around 2m22s, see Fig. 15(d), the robotic arm is again using the automatic operation to perform the sanding on a pre-established point of the workpiece surface;"
      where: "§5.3, Fig. 15(b)-(d)"
      checks: [modes_both_occur, auto_resumes_stage]
    - quote: "Since the above cycle can be interrupted by the manual operation, when the robot system goes back to automatic operation, it resumes the stage where it was before the interruption."
      where: "§3.4.2"
      checks: [auto_resumes_stage, auto_stage_order]
    - quote: "at around 3m00s, see Fig. 15(e), the workpiece (i.e., the car door) is relocated; and at around 3m25s, see Fig. 15(f), the human operator is again guiding the tool to perform the sanding on an arbitrary region of the workpiece surface, which is done properly despite the previous workpiece relocation due to the real-time information supplied by the 3D camera network."
      where: "§5.3, Fig. 15(e), Fig. 15(f)"
      checks: [auto_points_reached_after_relocation]   # checks the automatic points on the moved door; the manual sanding after it is not checked separately
    - quote: "That is, the tool approaching and perpendicularity are properly controlled by the robot system despite the previous workpiece relocation."
      where: "§5.3, Fig. 15"
      checks: [never_collides, rigid_parts_never_touch]   # perpendicularity is not checked in this experiment
    - quote: "The maximum workpiece position error given by the used 3D camera network was around 1mm, which was acceptable for the proposed application."
      where: "§5.1"
      checks: [pose_estimate_error]   # the estimate the controller used, after the calibration with the robot (hrc_drake/perception/camera_calibration.py)
  not_claimed_by_paper: [stays_inside_boundary, outside_region_max, signals_finite, pose_estimate_rotation, extrinsics_after_calibration]

# ---------------------------------------------------------------------------------------------
# 003_add137451ab957de.txt: bimanual cell (§6.3, Experiments 1-7)

sanding-random-push:
  paper: 000_a0458bdf489b65e5.txt
  claims:
    - quote: "guaranteeing a smooth approach to the workpiece and confining the tool within the allowed area close to the workpiece."
      where: "Abstract"
      checks: [free_distance_positive, free_outside_region]   # one drawn push per run; `hrc-drake sweep` tests how often
    - quote: "a boundary constraint becomes active to prevent the tool from leaving the allowed area close to the workpiece."
      where: "§3.2"
      checks: [free_sigma_max, free_outside_region]
    - quote: "The maximum workpiece position error given by the used 3D camera network was around 1mm, which was acceptable for the proposed application."
      where: "§5.1"
      checks: [pose_estimate_error]   # the estimate the controller used, after the calibration with the robot (hrc_drake/perception/camera_calibration.py)
  not_claimed_by_paper: [signals_finite, pose_estimate_rotation, extrinsics_after_calibration]

sanding-camera-bump:
  paper: 000_a0458bdf489b65e5.txt
  claims:
    - quote: 'Note that the reduction rate is roughly constant during the interval 2.3s-6.3s, see the middle graph of Fig. 5(a) This is because the tool guidance of the manual operation in Level 3 converts the small weight, which is constant, to a downward speed $v_{n,z}$ for the end-effector of the robotic arm'
      where: "§5.3, Fig. 5(a)"
      checks: [approach_admittance_follow]
    - quote: 'as shown in the bottom graph of Fig. 5(a) at about 6.3s the approach constraint becomes active. From then, the distance reduction rate and the negative vertical velocity $v_{n,z}$ of the end-effector of the robotic arm are progressively reduced due to the approach constraint in Level 1.'
      where: "§5.3, Fig. 5(a)"
      checks: [approach_rate_bound]   # the activation time (6.3 s) itself is not checked
    - quote: 'Finally, at about 22s the robot arm approximately reaches the security distance, i.e., $d = \epsilon_d$, and stops its movement.'
      where: "§5.3, Fig. 5(a)"
      checks: [approach_rest_distance, approach_at_rest, approach_distance_positive]   # the time (22 s) is not checked
    - quote: 'A graph relating the distance and the distance reduction rate is shown in Fig. 5(b), where it can be appreciated that the system has a switching behavior (as usual in SMC) around the boundary of the approach constraint, which is obtained from (10) as $\dot{d} = -(1/K_2)(d - \epsilon_d)$.'
      where: "§5.3, Fig. 5(b), Eq. (10)"
      checks: [approach_rate_bound]
    - quote: "In particular, the first and second graphs show that the values of roll and yaw angles are very similar to the reference values supplied by the machine vision system, which is due to the orientation control implemented in Level 2. Moreover, the yaw angle is approximately constant, see the bottom graph."
      where: "§5.3, Fig. 6"
      checks: [approach_tool_axis_on_normal, approach_no_spin]
    - quote: "The Cartesian position of the end-effector of the robotic arm in the first experiment is represented in Fig. 7, where it can be noted that the trajectory followed by the robot end-effector is approximately a vertical straight line of about 0.25m."
      where: "§5.3, Fig. 7"
      checks: []
    - quote: "The maximum workpiece position error given by the used 3D camera network was around 1mm, which was acceptable for the proposed application."
      where: "§5.1"
      checks: [pose_estimate_error]   # the estimate the controller used, after the calibration with the robot (hrc_drake/perception/camera_calibration.py)
    - quote: "Moreover, note that the camera network represents a *redundant* system that provides accuracy and robustness, e.g., when the robot or human operator occlude the field of view of a camera, the remaining cameras are able to properly locate the workpiece."
      where: "§1.3.2"
      checks: [bump_detected_cam1, bump_recovered_cam1]   # 000 calibrates its cameras once; a camera knocked on its mount is this project's scenario: the others locate the workpiece while it is re-estimated
  not_claimed_by_paper: [signals_finite, pose_estimate_rotation, extrinsics_after_calibration]

bimanual-wr-boundary:
  paper: 003_add137451ab957de.txt
  claims:
    - quote: "In Experiment 1 the WR is teleoperated (WR Level 3) so that the reference position commanded by the human operator is outside the allowed workspace, i.e., the 3D superellipsoid, thus activating the boundary constraint (WR Level 1) and keeping the workpiece inside the intended area, see the video (Video of Experiment 1, 2021)."
      where: "§6.3.1, Experiment 1"
      checks: [wr_reference_outside, wr_boundary_within_band]
    - quote: "Observe that this constraint is activated during two intervals, approximately from 19s to 50s and from 105s and 179s, and during the whole time of the experiment, the workpiece center is kept within the boundary, as can be seen in Fig. 6."
      where: "§6.3.1, Fig. 5, Fig. 6"
      checks: [wr_boundary_activations, wr_boundary_within_band]   # >= 2 intervals; their times are not checked
    - quote: "Particularly, in Fig. 6 it can be appreciated that the reference position often surrounds the boundary, while the workpiece center travels along it without surpassing it."
      where: "§6.3.1, Fig. 6"
      checks: [wr_reference_outside, wr_centre_slides, wr_boundary_within_band]
    - quote: "It also can be seen that this boundary is a superellipsoid relative to the initial position of the center of the workpiece."
      where: "§6.3.1, Fig. 6"
      checks: []
  not_claimed_by_paper: [contact_kept, force_mean_near_reference, commands_finite, signals_finite]

bimanual-wr-orientation:
  paper: 003_add137451ab957de.txt
  claims:
    - quote: "In Experiment 2 the WR is teleoperated (WR Level 3) so that the angular references for the workpiece are beyond the allowed maximum angles (relative to its initial angular position), thus activating the angular restriction (WR Level 2) and keeping the workpiece angular position within the permitted interval, see the video (Video of Experiment 2, 2021)."
      where: "§6.3.1, Experiment 2"
      checks: [wr_alpha_within_limit, wr_beta_within_limit, wr_gamma_within_limit]
    - quote: 'The restrictions are activated as follows to prevent the constraint functions $\sigma_{w2,i}$ surpassing the zero value: first, the pitch restriction is activated twice, then the roll restriction is also activated twice, then the yaw restriction is activated once and, finally, all restrictions are activated simultaneously.'
      where: "§6.3.1, Fig. 7"
      checks: [wr_alpha_limit_activated, wr_beta_limit_activated, wr_gamma_limit_activated]   # each row activated at least once; order, counts and the simultaneous activation are not checked
    - quote: "During the second activation of the roll restriction and the activation of the yaw restriction, the pitch angle reference remains close to its limit, so its restriction is intermittently activated and deactivated."
      where: "§6.3.1, Fig. 7"
      checks: []
    - quote: "All this information is completed by observing Fig. 8, which shows how the angular reference goes beyond the permitted limits, while the actual position of the workpiece center always respects those limits."
      where: "§6.3.1, Fig. 8"
      checks: [wr_alpha_within_limit, wr_beta_within_limit, wr_gamma_within_limit]
  not_claimed_by_paper: [contact_kept, force_mean_near_reference, commands_finite, signals_finite]

bimanual-str-boundary:
  paper: 003_add137451ab957de.txt
  claims:
    - quote: "In this experiment, the STR is teleoperated (STR Level 3) so that the reference position for the tool tip in local coordinates of the workpiece frame tries to guide the tool beyond its permitted area of work, thus activating the boundary constraint and keeping the tool inside the allowed area, see the video (Video of Experiment 3, 2021)."
      where: "§6.3.2, Experiment 3"
      checks: [str_boundary_within_band, str_tool_on_board]   # that the reference leaves the region and Level 1 activates is not checked
    - quote: "Observe that this constraint is activated for an interval of approximately 131s (from 31s to 132s) and during the whole time of the experiment, the STR tool is kept within the boundary, as can be seen in Fig. 10."
      where: "§6.3.2, Fig. 9, Fig. 10"
      checks: [str_boundary_within_band, str_tool_on_board]   # the activation interval is not checked
    - quote: "Thus, despite that the reference tries to take the tool tip out of the allowed area (i.e., the 2D modified superellipse), the actual tool tip always stays within due to the activation of the control law of the boundary constraint (STR Level 1), which has a higher priority than the reference tracking control law (STR Level 3)."
      where: "§6.3.2, Fig. 10"
      checks: [str_boundary_within_band, str_tool_on_board]
    - quote: "Several frames of the video of Experiment 3 depicted in Fig. 11 show how the surface treatment tool never leaves the workpiece area. This is due to the fact that the allowed area, a modified superellipse (28), has been calculated taking into account both the workpiece dimensions and the tool diameter, see Fig. 10."
      where: "§6.3.2, Fig. 11, Eq. (28)"
      checks: [str_tool_on_board]
    - quote: 'In particular, it can be seen that, thanks to the control law in Level 2 of the STR, all three functions are switching around zero, i.e., $\{F_z \approx F_{z,ref}, F_\alpha \approx 0, F_\beta \approx 0\}$, which means that the surface treatment is being performed properly. That is, the tool pressure and perpendicularity are kept regardless of the changes on the workpiece and treatment tool positions, which are commanded by the human user, and even though the sudden deformations of the methacrylate workpiece.'
      where: "§6.3.2, Fig. 12, Eqs. (51)-(53)"
      checks: [contact_kept, force_mean_near_reference]   # the torques (F_α, F_β ≈ 0) and perpendicularity are not checked in this experiment
  not_claimed_by_paper: [commands_finite, signals_finite]

bimanual-moving-boundary:
  paper: 003_add137451ab957de.txt
  claims:
    - quote: "Being so, in Experiment 4, the WR moves the workpiece along its end-effector X-axis (note that the end-effector Z-axis is along the last link of the robot, as usual) following a sinusoidal movement of amplitude 12cm and time period 30s, while the STR tries to keep the treatment tool still, so the boundary approaches the tool and its constraint goes active, pushing the tool and keeping it inside the permitted area, see the video (Video of Experiment 4, 2021)."
      where: "§6.3.2, Experiment 4"
      checks: [str_boundary_within_band, str_tool_on_board]
    - quote: "Observe that in Fig. 13, which presents a set of frames from the video of Experiment 4, the tool is pushed away from the workpiece limits when those limits reach the tool."
      where: "§6.3.2, Fig. 13"
      checks: [str_tool_on_board]
    - quote: "In fact, the boundary constraint is activated before the tool reaches the limits, thanks to the variation in the distance between the tool and the boundary being computed in the modified constraint function ϕ_{s1} (see Section 3.3), allowing the STR to anticipate, as can be seen in graphs in Fig. 14, which show the functions and activation of the first control law, where ϕ_{s1} surpasses the threshold and activates the constraint well before σ_{s1} is in risk of surpassing it."
      where: "§6.3.2, Fig. 14"
      checks: [str_boundary_anticipates]
    - quote: "Note that, compared to the same functions in Fig. 9, in this case σ_{s1} is kept further away from the limit, since, in this case, the boundary is moving, so σ_{s1} changes faster, which is reflected in higher values of ϕ_{s1} ."
      where: "§6.3.2, Fig. 14"
      checks: [str_tool_kept_inside]
    - quote: "This is reflected in Fig. 15 as well, where the distance from the STR tool to the limits of the modified superellipse tends to be bigger than that displayed in Fig. 10 of Experiment 3, where the boundary remains static and, so, the surface treatment tool can approach the boundary more slowly."
      where: "§6.3.2, Fig. 15"
      checks: [str_tool_kept_inside]
  not_claimed_by_paper: [contact_kept, force_mean_near_reference, commands_finite, signals_finite]

bimanual-push:
  paper: 003_add137451ab957de.txt
  claims:
    - quote: "In this experiment, the WR moves the workpiece back and forth following its end-effector Z-axis with a sinusoidal movement of amplitude 5cm and time period 20s, thus pushing the surface treatment tool while the STR is teleoperated while it tries to keep contact without impeding the workpiece advance."
      where: "§6.3.2, Experiment 5"
      checks: [contact_kept]
    - quote: "Several frames of the video of Experiment 5 have been selected in Fig. 16 to show the moment of the change of course in the movement of the workpiece, and how contact is correctly maintained."
      where: "§6.3.2, Fig. 16"
      checks: [contact_kept]
    - quote: "Graphs shown in Fig. 17 back this visual observation: during the whole experiment, pressure over the surface of the workpiece oscillates around the 20N reference, being its higher value 52.51 N and its lower value 2.33N, over 0N, so contact is ensured."
      where: "§6.3.2, Fig. 17"
      checks: [contact_kept, force_mean_near_reference]   # the 52.51 N peak is not checked
    - quote: "Although it is not the main purpose of this experiment, these graphs also show how perpendicularity is kept thanks to the constant correction of the torque exerted over the F/T sensor, so it always oscillates about 0, without deviating to one side or the other."
      where: "§6.3.2, Fig. 17"
      checks: []   # torque_checks is not in this experiment's CHECKS
    - quote: "Note that the orientation of the STR tool is kept relatively still, with variations between peaks of 9.25° and 5.72° in roll and pitch angles, respectively, which are small deviations taking into account that the workpiece is not a totally rigid surface, so the orientation must be adapted, especially when the tool approaches the limits of the workpiece, where it is less rigid."
      where: "§6.3.2, Fig. 18"
      checks: [tool_roll_ptp, tool_pitch_ptp]
    - quote: "As explained above, the STR boundary restriction is also respected, as can be seen in Fig. 19"
      where: "§6.3.2, Fig. 19"
      checks: [str_boundary_within_band, str_tool_on_board]
  not_claimed_by_paper: [commands_finite, signals_finite]

bimanual-tilt:
  paper: 003_add137451ab957de.txt
  claims:
    - quote: "In this experiment, the workpiece describes an automatic sinusoidal movement of amplitude 15° for roll and pitch angles and 30° for yaw angle, and time period 40s for all three orientation angles. As it can be observed in the video (Video of Experiment 6, 2021), the STR is able to adjust successfully to these changes while being teleoperated."
      where: "§6.3.2, Experiment 6"
      checks: [tool_perpendicular, contact_kept]
    - quote: "It must be noted that in all cases, the STR has been able to adapt correctly, keeping the tool orthogonal to the surface of the workpiece without detaching from it."
      where: "§6.3.2, Fig. 20"
      checks: [tool_perpendicular, contact_kept]
    - quote: "Studying graphs in Fig. 21, which show F/T measurements, it is observed a similar situation to that of the former experiment, where perpendicularity is kept and that is reflected in the control law being able to keep the torque values oscillating around 0."
      where: "§6.3.2, Fig. 21"
      checks: [torque_alpha_sign_changes, torque_beta_sign_changes, tool_perpendicular]
    - quote: "Note that torque values do not stay in a negative or positive torque value for intervals longer than 3s (roll) and 4s (pitch) in the worst cases, which means the control law is able to adjust the orientation even when the workpiece orientation is changing and the STR is being teleoperated simultaneously."
      where: "§6.3.2, Fig. 21"
      checks: [torque_alpha_sign_changes, torque_beta_sign_changes]   # both checked against 4 s (the roll's 3 s is not)
    - quote: "Moreover, similarly to Experiment 5 above, the STR boundary constraint is also activated and able to keep the surface treatment tool inside the allowed modified superellipse even though the human teleoperator tries to guide it beyond the boundary, as can be seen in Fig. 22."
      where: "§6.3.2, Fig. 22"
      checks: [str_boundary_within_band, str_tool_on_board]
  not_claimed_by_paper: [force_mean_near_reference, commands_finite, signals_finite]

bimanual-teleop:
  paper: 003_add137451ab957de.txt
  claims:
    - quote: "even though the task is complex, the different restrictions introduced by both WR and STR control algorithms and the coordination between them, allows the user to successfully carry out the task without detaching the tool from the workpiece, losing perpendicularity between them or leaving the intended workspace for both robot arms, see the video (Video of Experiment 7, 2021)."
      where: "§6.3.3, Experiment 7, Fig. 23"
      checks: [contact_kept, tool_perpendicular, wr_boundary_within_band, str_boundary_within_band, str_tool_on_board]
    - quote: "First, it must be noted that the angular movement limitation of the workpiece (WR Level 2) is still able to achieve its desired behavior even when the STR is exerting pressure in the most unfavorable area (that is, close to the workpiece limits on the side to which it is tilted). This situation is highlighted in the first and third frames in Fig. 23, and its quantitative performance can be observed in graphs depicted in Fig. 24, which show how, during the whole experiment, the angular positions of the workpiece are kept within the allowed limits."
      where: "§6.3.3, Fig. 23, Fig. 24"
      checks: [wr_alpha_within_limit, wr_beta_within_limit, wr_gamma_within_limit]
    - quote: "The same as in Experiment 5 and Experiment 6, this performance can be checked by observing in Fig. 25 how force and torque keep oscillating around their reference points (20N and 0Nm, respectively), without significant continued deviations from them. This is thanks to the control law of STR Level 2 being always active."
      where: "§6.3.3, Fig. 25"
      checks: [contact_kept, force_mean_near_reference, torque_alpha_sign_changes, torque_beta_sign_changes]
    - quote: "it can be noted that nor the workpiece neither the surface treatment tool abandon their allowed workspace even though their teleoperation reference positions try to command them to do so, see Fig. 26 and Fig. 27, due to the WR Level 1 and STR Level 1, respectively."
      where: "§6.3.3, Fig. 26, Fig. 27"
      checks: [wr_boundary_within_band, wr_reference_outside, wr_boundary_activations, str_boundary_within_band, str_tool_on_board]
    - quote: "In Fig. 28, note that WR Level 1 and Level 2 (boundary constraint and angular position restriction) only register activity when the teleoperator tries to break those restrictions (see Fig. 26 and Fig. 24), while WR Level 3 and Level 4 (reference tracking and redundancy resolution) area always active, although the reference tracking level is noticeably more active when it is trying to follow a reference that is blocked by WR Level 1 and Level 2, because the position error cannot be overcome."
      where: "§6.3.3, Fig. 28"
      checks: []
    - quote: "In Fig. 29, observe that STR Level 2 (F/T control) is always active because it is a conventional SMC, see Section 3.1 and Eq. (21), and STR Level 3 (reference tracking) is also active, since it is a continuous control. However, STR Level 1 only activates when the teleoperator tries to surpass the boundary, see Fig. 27."
      where: "§6.3.3, Fig. 29, Eq. (21)"
      checks: []
  not_claimed_by_paper: [wr_centre_slides, commands_finite, signals_finite]
