# Calibration: nominal physics (the validation protocol's), no latency, no noise, the hand's weight
# carried. Replaying validated grasps on the stand-in under this profile succeeds as in sim, so a
# gap measured under another profile is that profile's, not the stand-in's (dexfactory transfer).
name: ideal
friction_scale: 1.0
actuator_gain_scale: 1.0
joint_damping_scale: 1.0
object_mass_scale: 1.0
command_latency_s: 0.0
hand_weight_carried: 1.0
joint_noise_std: 0.0
torque_noise_std: 0.0
camera_noise_std: 0.0
tactile_blur_sigma_px: 0.0
tactile_noise_std: 0.0
tactile_dropout_prob: 0.0
seed: 0
