# Domain randomisation used for synthesis and validation replicas (the first seed's ranges).
# Each world of a batch draws its own values; the draw is stored with every grasp.
name: default
object_scale: {min: 0.8, max: 1.2}      # x nominal size (synthesis: stage-1 search range)
friction: {min: 0.3, max: 1.0}          # hand-object sliding friction
object_mass: {min: 0.05, max: 0.3}      # kg (the validation protocol pins 0.1 kg unless randomised)
actuator_gain: {min: 0.8, max: 1.2}     # x position-actuator kp
joint_damping: {min: 0.8, max: 1.2}     # x joint damping
table_height: {min: -0.05, max: 0.05}   # m, offset of the table top (tabletop lift test)
camera_pos_noise: {min: 0.0, max: 0.02} # m, std of the camera position jitter (rendering)
camera_rot_noise_deg: {min: 0.0, max: 3.0}
light_intensity: {min: 0.6, max: 1.4}   # x nominal diffuse light
tactile_noise: none                     # preset in randomization/tactile/
