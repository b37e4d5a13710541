# Allegro Hand V4 on a Franka Panda, driven through the allegro_hand_ros2 topics.
name: allegro_v4
hand: allegro
driver: allegro_ros2
native_control_hz: 333        # the Allegro's own joint PD loop
joint_state_hz: 100           # what we record
control_hz: 20                # retargeted targets
safety_margin_deg: 5.0        # targets clamped this far inside the mechanical stops
max_joint_velocity: 3.0       # rad/s, per joint, on commanded targets (QA rejects > 5 rad/s spikes)
workspace:                    # Cartesian box for the wrist, arm base frame, metres
  center: [0.5, 0.0, 0.25]
  size: [0.4, 0.4, 0.4]
cameras:
  - {name: overview, serial: "", width: 640, height: 480, fps: 30}
  - {name: wrist, serial: "", width: 640, height: 480, fps: 30}
tactile:
  fingers: [thumb, index, middle]
  fps: 30
  serials: {thumb: D20001, index: D20002, middle: D20003}
sync_slop_s: 0.015
ros2:
  state_topic: /allegroHand_0/joint_states
  command_topic: /allegroHand_0/joint_cmd
  estop_topic: /allegroHand_0/lib_cmd
