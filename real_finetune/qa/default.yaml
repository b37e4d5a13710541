# Episode filters of the first seed ("Post-Process Tactile Data and Validate Quality").
name: default
max_residual_mm: 5.0          # retargeting residual at any step
min_finger_contacts: 3        # during the stable grasp phase
min_palm_grasp_contacts: 2    # palm-opposition (power) types where the episode records palm contact: palm + digit groups
max_joint_velocity: 5.0       # rad/s spike = teleoperation glitch
velocity_window_s: 0.03       # velocity over 30 ms: differencing single 100 Hz samples makes ~2.5 rad/s of encoder noise
max_tactile_dropout: 0.02     # fraction of frames lost per sensor
min_stable_grasp_s: 2.0       # contact (>= min_finger_contacts) held this long
contact_gap_s: 0.1            # contact flicker up to this long does not break the hold
max_mean_jerk: 400.0          # rad/s^3, mean |jerk| of the joint trajectory
contact_depth_m: 0.0005       # tactile contact = deformation > 0.5 mm
lift_height_m: 0.05           # task success: object raised this far
stable_phases: [hold, lift]   # phases that make up the stable grasp phase
