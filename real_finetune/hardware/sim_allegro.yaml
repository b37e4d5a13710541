# The simulated stand-in: a MuJoCo twin of an Allegro V4 station with the same rates and limits.
name: sim_allegro
hand: allegro
driver: sim
native_control_hz: 500        # physics rate of the twin (dt 0.002 s)
joint_state_hz: 100
control_hz: 20
safety_margin_deg: 5.0
max_joint_velocity: 3.0
workspace:                    # world frame of the twin; the object sits at the origin on the table
  center: [0.0, 0.0, 0.2]
  size: [0.4, 0.4, 0.4]
cameras:
  - {name: overview, serial: "", width: 64, height: 48, fps: 30}
  - {name: wrist, serial: "", width: 64, height: 48, fps: 30}
tactile:
  fingers: [thumb, index, middle]
  fps: 30
  serials: {}
sync_slop_s: 0.015
