# No gap: the stand-in behaves exactly like the nominal model (for debugging the pipeline).
name: ideal
friction_scale: 1.0
actuator_gain_scale: 1.0
joint_damping_scale: 1.0
object_mass_scale: 1.0
command_latency_s: 0.0
joint_noise_std: 0.0
torque_noise_std: 0.0
camera_noise_std: 0.0
tactile_blur_sigma_px: 0.0
tactile_noise_std: 0.0
tactile_dropout_prob: 0.0
seed: 0
