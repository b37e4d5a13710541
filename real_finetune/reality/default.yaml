# How the sim stand-in's "reality" differs from the training randomisation (DESIGN.md
# randomization/default.yaml): deliberately outside or at the edge of its ranges, so
# sim-to-real gaps measured against it are non-zero.
name: default
friction_scale: 1.5           # rubber fingertip pads grip better than the nominal 0.6 sliding friction (0.9)
actuator_gain_scale: 0.8      # servo stiffness lower than the model's kp
joint_damping_scale: 1.5
object_mass_scale: 1.3
command_latency_s: 0.03       # targets reach the motors this late
hand_weight_carried: 1.0      # the arm and the servos' gravity feed-forward carry the hand (1 = all of it)
joint_noise_std: 0.004        # rad, encoder noise on reported joint positions
torque_noise_std: 0.01        # N·m
camera_noise_std: 4.0         # uint8 units of pixel noise
tactile_blur_sigma_px: 1.2    # worn gel: blurrier contact images
tactile_noise_std: 3.0        # uint8 units
tactile_dropout_prob: 0.005   # chance a tactile frame is lost
seed: 0
